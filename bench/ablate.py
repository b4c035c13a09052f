"""Ablations of the controller's training (issue 9, item 3): train variants alike, benchmark them, print ratios.

Each variant (``saytap_eval/sim/ablation.py``: ``baseline``, ``look_ahead=8``, ``phase_input``,
``foot_clearance=0.5``, or settings joined by ``+``) is trained in ``OUT/<variant>/`` with the same
seed, the same base configuration and the same start (``--init-from``: a checkpoint.pt, adapted to
the variant's observation by ``saytap_eval/sim/train/warm_start.py``), one after another. Then each is run on
the benchmark suites (``paper`` and ``wide``, nominal dynamics unless ``--dynamics`` names more)
and gets a controller card (``CARD.md``, compared with the baseline's); the table of goal rates,
agreement and falls with their ratios to the baseline is printed and written to
``OUT/ablation.md`` and ``OUT/ablation.csv``.

Resumable: a variant whose folder holds a policy.pt of ``--iterations`` iterations is not trained
again (an unfinished one continues from its checkpoint.pt), and one whose benchmark was run with
the same settings (``ablation_eval.json``) is not run again. Example, on a 16-core machine::

    python bench/ablate.py --iterations 300 --envs 2048 --nthread 12 --torch-threads 4 \\
        --variants baseline,look_ahead=8,phase_input,foot_clearance=0.5 \\
        --init-from policy/v2/training/checkpoint.pt --out runs/ablate --seeds 2

Smoke test (seconds; the numbers mean nothing)::

    nice -n 19 python bench/ablate.py --iterations 2 --envs 16 --variants baseline,look_ahead=8 \\
        --out /tmp/ablate-smoke --seeds 1 --seconds 1 --nthread 1
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path


def parse_args(argv: list[str] | None):
    from saytap_eval.sim.benchmark.card import SUITE_ORDER
    from saytap_eval.sim.train.ablation import parse_variants

    ap = argparse.ArgumentParser(prog="python bench/ablate.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--variants", required=True, help="comma-separated, e.g. baseline,look_ahead=8,phase_input")
    ap.add_argument("--iterations", type=int, required=True, help="PPO iterations per variant")
    ap.add_argument("--envs", type=int, required=True, help="robots per PPO iteration")
    ap.add_argument("--out", required=True, help="one folder per variant goes here")
    ap.add_argument("--init-from", default=None, metavar="CHECKPOINT", help="every variant starts from this checkpoint.pt")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--distribution", choices=("paper", "wide"), default="wide",
                    help="training patterns (default wide, as `saytap-eval train`)")
    ap.add_argument("--no-dynamics-randomization", action="store_true", help="the paper's App. D randomisation only")
    ap.add_argument("--entropy-coef", type=float, default=None, help="PPO entropy bonus (default legged_gym's 0.01)")
    ap.add_argument("--torch-threads", type=int, default=1)
    ap.add_argument("--nthread", type=int, default=None,
                    help="MuJoCo rollout threads in training (default: the machine's cores, at most 16)")
    ap.add_argument("--checkpoint-every", type=int, default=25)
    ap.add_argument("--max-minutes", type=float, default=None,
                    help="per variant: stop at the first checkpoint past this wall time (a later call continues)")
    ap.add_argument("--seeds", type=int, default=2, help="benchmark seeds")
    ap.add_argument("--seconds", type=float, default=10.0, help="benchmark rollout length")
    ap.add_argument("--suites", nargs="+", choices=SUITE_ORDER, default=list(SUITE_ORDER))
    ap.add_argument("--dynamics", nargs="+", default=["nominal"], metavar="NAME", help="benchmark presets")
    args = ap.parse_args(argv)
    try:
        args.variant_list = parse_variants(args.variants)
    except ValueError as exc:
        ap.error(str(exc))
    for flag, value, lo, hi in (("--iterations", args.iterations, 1, 10**6), ("--envs", args.envs, 1, 65536),
                                ("--seeds", args.seeds, 1, 100), ("--torch-threads", args.torch_threads, 1, 256),
                                ("--checkpoint-every", args.checkpoint_every, 1, 10**6)):
        if not lo <= value <= hi:
            ap.error(f"{flag} {value}: must be in [{lo}, {hi}]")
    if not 0 < args.seconds <= 600:
        ap.error(f"--seconds {args.seconds}: must be in (0, 600]")
    if args.max_minutes is not None and not 0 < args.max_minutes <= 10**6:
        ap.error(f"--max-minutes {args.max_minutes}: must be in (0, 1e6]")
    if args.entropy_coef is not None and not 0 <= args.entropy_coef <= 1:
        ap.error(f"--entropy-coef {args.entropy_coef}: must be in [0, 1]")
    if args.init_from and not Path(args.init_from).is_file():
        ap.error(f"--init-from: no checkpoint at {args.init_from}")
    from saytap_eval.sim.dynamics import preset_names

    unknown = [d for d in args.dynamics if d not in preset_names()]
    if unknown:
        ap.error(f"unknown dynamics preset {', '.join(unknown)}; choose from {', '.join(preset_names())}")
    args.nthread = args.nthread or min(16, os.cpu_count() or 1)
    return args


def base_config(args):
    from saytap_eval.sim.config import default_config

    return replace(default_config(), seed=args.seed, distribution=args.distribution, nthread=args.nthread,
                   dynamics_randomization=not args.no_dynamics_randomization)


def finished(folder: Path, iterations: int) -> bool:
    """A policy.pt exported after ``iterations`` iterations (train writes meta.json beside it)."""
    meta = folder / "meta.json"
    if not (folder / "policy.pt").exists() or not meta.exists():
        return False
    return int(json.loads(meta.read_text()).get("iterations", 0)) >= iterations


def stale_reason(folder: Path, sim, init_from: str | None) -> str | None:
    """Why the run stored in ``folder`` is not this variant's (another configuration or start), or None."""
    from saytap_eval.sim.train.ppo import config_difference

    meta = folder / "meta.json"
    if not meta.exists():
        return None
    stored = json.loads(meta.read_text())
    why = config_difference(stored, sim, this="this variant's")
    if why:
        return why
    started = (stored.get("init_from") or {}).get("checkpoint")
    if started != (str(init_from) if init_from else None):
        return f"it started from {started or 'scratch'}, this variant from {init_from or 'scratch'}"
    return None


def train_variant(args, variant, folder: Path, say) -> None:
    from saytap_eval.sim.config import PPOConfig
    from saytap_eval.sim.train.ppo import train

    why = stale_reason(folder, variant.apply(base_config(args)), args.init_from)
    if why:
        print(f"ablate.py: {folder} holds another run ({why}); use another --out", file=sys.stderr)
        raise SystemExit(2)
    if finished(folder, args.iterations):
        say(f"[{variant.name}] trained already ({args.iterations} iterations): skipped")
        return
    resume = (folder / "checkpoint.pt").exists()
    ppo = PPOConfig() if args.entropy_coef is None else PPOConfig(entropy_coef=args.entropy_coef)
    say(f"[{variant.name}] {'resuming' if resume else 'training'}: {args.iterations} iterations x {args.envs} robots")
    t0 = time.time()
    train(folder, args.envs, args.iterations, resume=resume, torch_threads=args.torch_threads,
          checkpoint_every=args.checkpoint_every, sim=variant.apply(base_config(args)),
          say=lambda m: say(f"[{variant.name}] {m}"), ppo=ppo, max_minutes=args.max_minutes,
          init_from=Path(args.init_from) if args.init_from else None)
    say(f"[{variant.name}] trained in {time.time() - t0:.0f} s")


def evaluate_variant(args, variant, folder: Path, compare: Path | None, say):
    """The variant's benchmark_summary.csv (run now unless an identical run is stored), and its card."""
    import pandas as pd

    from saytap_eval.sim.benchmark.card import run_all, write_card

    settings = {"seeds": args.seeds, "seconds": args.seconds, "suites": list(args.suites),
                "dynamics": list(args.dynamics), "policy_mtime": (folder / "policy.pt").stat().st_mtime}
    stamp, summary = folder / "ablation_eval.json", folder / "benchmark_summary.csv"
    if stamp.exists() and summary.exists() and json.loads(stamp.read_text()) == settings:
        say(f"[{variant.name}] benchmarked already with these settings: skipped")
        return pd.read_csv(summary)
    t0 = time.time()
    frames, skipped = run_all(folder, args.seeds, args.seconds, tuple(args.suites), args.dynamics,
                              say=lambda m: say(f"[{variant.name}] {m}"))
    cmd = (f"python -m saytap_eval.sim.benchmark.card {folder} --seeds {args.seeds} --seconds {args.seconds:g} "
           f"--suites {' '.join(args.suites)} --dynamics {' '.join(args.dynamics)}")
    write_card(folder, frames, seconds=args.seconds, skipped=skipped, command=cmd, compare=compare)
    stamp.write_text(json.dumps(settings) + "\n")
    say(f"[{variant.name}] benchmarked in {time.time() - t0:.0f} s")
    return pd.read_csv(summary)


def main(argv: list[str] | None = None) -> int:
    from saytap_eval.sim.train.ablation import BASELINE, table

    args = parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    say = lambda m: print(m, flush=True)  # noqa: E731
    variants = args.variant_list
    # the reference is evaluated first, so that every other card can show it beside its own numbers
    ref = next((v for v in variants if v.name == BASELINE), variants[0])
    for v in variants:
        train_variant(args, v, out / v.folder, say)
    summaries = {ref.name: evaluate_variant(args, ref, out / ref.folder, None, say)}
    for v in variants:
        if v is not ref:
            summaries[v.name] = evaluate_variant(args, v, out / v.folder, out / ref.folder, say)
    summaries = {v.name: summaries[v.name] for v in variants}  # the order given
    done = {v.name: json.loads((out / v.folder / "meta.json").read_text()).get("iterations") for v in variants}
    frame, text = table(summaries, ref.name, iterations=done)
    start = f"from `{args.init_from}`" if args.init_from else "from scratch"
    header = (f"Ablation: {args.iterations} iterations x {args.envs} robots per variant, seed {args.seed}, {start}; "
              f"distribution {args.distribution}, dynamics randomization {not args.no_dynamics_randomization}; "
              f"benchmark {args.seeds} seed(s) x {args.seconds:g} s. Ratios divide by `{ref.name}`.")
    print("\n" + header + "\n\n" + text)
    (out / "ablation.md").write_text(header + "\n\n" + text + "\n")
    frame.to_csv(out / "ablation.csv", index=False)
    return 0


if __name__ == "__main__":
    sys.exit(main())
