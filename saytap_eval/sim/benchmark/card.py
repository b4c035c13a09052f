"""Generate a controller's card from its benchmark runs: ``CARD.md``, the CSVs and the learning curve.

The card is never edited by hand. One command regenerates it for a policy folder (``policy.pt``,
and ``progress.csv`` if the controller was trained here)::

    python -m saytap_eval.sim.benchmark.card policy/v4 --seeds 2

It runs the ``paper`` and ``wide`` suites (``suites.py``) on the nominal model and on every other
dynamics preset (``dynamics.py``; ``menagerie`` only where ``MENAGERIE_ROOT`` is set), then writes
``benchmark.csv`` (one row per rollout, with its suite and dynamics), ``benchmark_summary.csv``
(one row per suite and dynamics) and ``CARD.md`` into the folder. ``write_card`` takes the frames,
so the text can be rebuilt from the stored CSV (``--from-csv``) without simulating again.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import pandas as pd

from saytap_eval.sim.benchmark import demands, distill_card
from saytap_eval.sim.benchmark.compare import comparison as compare_cards
from saytap_eval.sim.benchmark.envelope import section as envelope_section
from saytap_eval.sim.benchmark.goals import ISSUE9, ISSUE19, ISSUE20, all_goals, teacher_shares
from saytap_eval.sim.benchmark.goals import markdown as goals_markdown
from saytap_eval.sim.benchmark.run import (
    GOAL_CONTACT,
    GOAL_VX,
    _table,
    _total,
    benchmark_tables,
    run_suites,
    summary_row,
)
from saytap_eval.sim.config import MACHINE_FIELDS, PPOConfig, default_config
from saytap_eval.sim.controllers import envelope as envelopes
from saytap_eval.sim.controllers.policy import MLPPolicy
from saytap_eval.sim.dynamics import get_preset, preset_names
from saytap_eval.sim.obs import ObsOptions

SUITE_ORDER = ("paper", "wide")


def learning_curve(progress: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    families = [c for c in progress.columns if c.startswith("contact_") and c != "contact_agreement"]
    fig, ax = plt.subplots(1, 4 if families else 3, figsize=(16 if families else 12, 3.2))
    x = progress["env_steps"] / 1e6
    for a, col, label in ((ax[0], "step_reward", "reward per step"), (ax[1], "contact_agreement", "contact agreement"),
                          (ax[2], "mean_episode_len", "mean episode length (steps)")):
        if col not in progress:
            continue
        a.plot(x, progress[col], lw=1)
        a.plot(x, progress[col].rolling(20, min_periods=1).mean(), lw=2)
        a.set_xlabel("environment steps (millions)")
        a.set_title(label, fontsize=10)
    if families:  # the per-family curve (issue 9): which gait families the training is still learning
        for col in families:
            ax[3].plot(x, progress[col].rolling(20, min_periods=1).mean(), lw=1.2, label=col[len("contact_"):])
        ax[3].set_xlabel("environment steps (millions)")
        ax[3].set_title("contact agreement by family (20-it mean)", fontsize=10)
        ax[3].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _training_section(folder: Path, meta: dict) -> str:
    lines = ["## Training"]
    if meta.get("iterations") is not None:
        line = f"- iterations: {meta['iterations']}"
        if isinstance(meta.get("env_steps"), int):
            line += f"; environment steps: {meta['env_steps']:,}"
            if meta.get("num_envs"):
                line += f" ({meta['num_envs']} robots x 24 steps per iteration)"
        lines.append(line)
    if meta.get("wall_s") is not None:
        lines.append(f"- wall time: {meta['wall_s'] / 60:.1f} min on {meta.get('machine', '?')} (CPU only), "
                     f"torch threads {meta.get('torch_threads', '?')}")
    if meta.get("ppo"):
        lines.append(f"- PPO (rsl-rl-lib, legged_gym settings): `{json.dumps(meta['ppo'])}`")
    if meta.get("config"):
        lines.append(f"- environment: `{json.dumps(meta['config'])}`")
    progress = distill_card.progress_file(folder)
    if progress is not None:
        p = pd.read_csv(progress)
        learning_curve(p, folder / "learning_curve.png")
        last = p.tail(20).mean(numeric_only=True)
        lines.append(f"- last 20 iterations: reward/step {last.get('step_reward', float('nan')):.4f}, contact agreement "
                     f"(stochastic policy) {last.get('contact_agreement', float('nan')):.3f}, mean episode length "
                     f"{last.get('mean_episode_len', float('nan')):.0f} steps")
        lines += ["", "![learning curve](learning_curve.png)"]
    else:
        lines.append("- no `progress.csv` in this folder: no learning curve")
    lines += distill_card.labels_section(meta, folder)
    return "\n".join(lines)


def _changes_section(meta: dict) -> str:
    """What this controller's training changed from the paper's configuration (read from its metadata)."""
    from dataclasses import asdict


    def differ(a, b) -> bool:
        return json.dumps(a, sort_keys=True) != json.dumps(b, sort_keys=True)

    lines = []
    for label, got, base in (("environment", meta.get("config") or {}, asdict(default_config())),
                             ("PPO", meta.get("ppo") or {}, asdict(PPOConfig()))):
        for k, v in got.items():
            if k not in base or k in MACHINE_FIELDS or not differ(base[k], v):
                continue
            if isinstance(v, dict) and isinstance(base[k], dict):
                # field by field (e.g. `rewards.foot_clearance`); a field the metadata lacks is older than
                # the option and means its default, so it is no change
                for sub, sv in v.items():
                    if sub in base[k] and differ(base[k][sub], sv):
                        lines.append(f"- {label} `{k}.{sub}`: `{json.dumps(sv)}` (paper configuration: "
                                     f"`{json.dumps(base[k][sub])}`)")
                continue
            lines.append(f"- {label} `{k}`: `{json.dumps(v)}` (paper configuration: `{json.dumps(base[k])}`)")
    start = meta.get("init_from") or {}
    if start.get("student"):
        whose = (f"the {start.get('labels', 0):,} teacher labels of `{start['labels_from']}`" if start.get("labels_from")
                 else f"its {start.get('labels', 0):,} teacher labels")
        lines.append(f"- started from the student `{start['student']}` and fine-tuned by PPO with a cloning term on "
                     f"{whose} (`saytap_eval/sim/train/finetune.py`): `{json.dumps(start.get('finetune', {}))}`")
    if start.get("checkpoint"):
        lines.append(f"- started from `{start['checkpoint']}` (iteration {start.get('iterations')}, "
                     f"{start.get('env_steps', 0):,} environment steps of that run)")
        if start.get("obs"):
            lines.append(f"- that checkpoint's observation (`{json.dumps(start['obs'])}`) was adapted to this one's: "
                         "shared inputs keep their weights, new ones start at zero (`saytap_eval/sim/train/warm_start.py`)")
    if not lines:
        return ""
    return "\n".join(["## Changes from the paper's configuration", ""] + lines)


def _ablation_section(folder: Path) -> str:
    """The ablation that chose this controller's changes (``bench/ablate.py``'s ablation.md, kept beside the weights)."""
    path = folder / "ablation.md"
    if not path.exists():
        return ""
    return "\n".join(["### Measured effect of the changes", "",
                      "The ablation the changes were chosen by (`bench/ablate.py`, its `ablation.md` kept in this folder; "
                      "each variant trained alike from the same start, then benchmarked):", "",
                      path.read_text().strip()])


def _overview(frames: dict[tuple[str, str], pd.DataFrame]) -> str:
    rows = [summary_row(df) for df in frames.values() if len(df)]
    lines = ["| suite | dynamics | runs | goals met | agreement | all-feet-down | kappa | stance recall | swing recall | "
             "mean vx error (m/s) | mean abs heading drift (deg) | mean abs sideways drift (m) | falls |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        f = lambda x, fmt=".3f": "-" if x != x else format(x, fmt)  # noqa: E731
        lines.append(f"| {r['suite']} | {r['dynamics']} | {r['runs']} | {r['goals_met']:.0%} | {f(r['agreement'])} | "
                     f"{f(r['chance'])} | {f(r['kappa'])} | {f(r['stance_recall'])} | {f(r['swing_recall'])} | "
                     f"{f(r['vx_error'])} | {f(r['abs_heading_deg'], '.1f')} | {f(r['abs_lateral_m'], '.2f')} | "
                     f"{r['falls']}/{r['runs']} |")
    return "\n".join(lines)


def _by_family(df: pd.DataFrame) -> str:
    return "\n".join(_table(df, ["family"], ["family"]) + [_total(df, 1)])


REFERENCE_INTRO = (
    "Reference controller `mpc`: convex MPC on a single rigid body (Di Carlo et al., IROS 2018) whose horizon is "
    "the next steps of the tiled template itself (`saytap_eval/sim/controllers/mpc/`). Ground forces come from a "
    "condensed QP (proxsuite, dense) with the swing legs' forces removed, a friction pyramid at 0.75 x the model's "
    "friction and normal-force bounds; stance torques J^T f are recomputed at every physics step (5 ms); swing "
    "feet follow Raibert footholds over each leg's own swing time. A flight longer than 0.16 s that lands on fewer "
    "than four feet is cut there, all four feet down for the rest (`MPCParams.max_flight`, since 2026-12-21: the "
    "wide suite has no such flight; the paper suite's bounds do). Unlike the learned controllers it reads the "
    "simulator's true base state and the model's friction, mass and joint damping: it is the closed loop's upper "
    "bound and feasibility oracle, not a robot's controller. No weights, no training.")


def write_card(folder: Path, frames: dict[tuple[str, str], pd.DataFrame], meta: dict | None = None,
               seconds: float = 10.0, skipped: dict[str, str] | None = None, command: str = "",
               compare: Path | None = None, reference: bool = False) -> Path:
    """Write ``CARD.md`` and the CSVs into ``folder`` from benchmark frames keyed by (suite, dynamics).

    Args:
        folder: the policy folder (``policy.pt`` and, if trained here, ``progress.csv``).
        frames: ``bench.run_benchmark`` results; the nominal frames get full tables, the presets an overview
            row and a by-family table each.
        meta: the training metadata (``policy.pt``'s ``meta``); read from the folder when None.
        seconds: the rollout length the frames were run with.
        skipped: presets not run, with the reason (e.g. menagerie without ``MENAGERIE_ROOT``).
        command: the command line that produced the frames, quoted in the card.
        compare: another controller's card folder shown beside this one (paired by run where its
            ``benchmark.csv`` holds the same runs: ``compare.py``).
        reference: the card of the reference controller (no weights or training; issue 19's goals).
    """

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if meta is None:
        meta = {} if reference else _read_meta(folder)
    obs = ObsOptions.from_config(meta.get("config")).actor  # the weights' input; the critic shows under changes
    distilled = str(meta.get("trainer", "")).startswith("distill")
    # a student's goals (issue 20) hold for a fine-tune of one too; its text is a PPO run's
    student = distilled or bool((meta.get("init_from") or {}).get("student"))
    pd.concat(list(frames.values()), ignore_index=True).to_csv(folder / "benchmark.csv", index=False)
    summary = pd.DataFrame([summary_row(df) for df in frames.values() if len(df)])
    summary.to_csv(folder / "benchmark_summary.csv", index=False)
    seeds = sorted({int(s) for df in frames.values() for s in df["seed"].unique()})
    parts = [
        "# Controller card", "",
        "Generated by `saytap_eval/sim/benchmark/card.py` from the benchmark runs below; do not edit by hand.", "",
        *([REFERENCE_INTRO, ""] if reference else [
            distill_card.INTRO if distilled else
            "A student distilled from the reference MPC, fine-tuned by PPO with a cloning term (issue 20; "
            "`saytap-eval finetune`), for the toolkit's simulated Unitree A1." if student else
            "PPO-trained contact-pattern controller for the toolkit's simulated Unitree A1 (paper Sec. 3.2, App. B-D).",
            f"Weights: `policy.pt` (actor MLP {obs.dim} -> [512, 256, 128] -> 12, ELU, used through the double pass"
            + ("" if obs.is_paper else f"; observation: {obs.describe()}, see `saytap_eval/sim/obs.py`") + ").", "",
            distill_card.training_section(folder, meta) if distilled else _training_section(folder, meta), "",
            _changes_section(meta), "", _ablation_section(folder), ""]),
        "## Benchmark", "",
        f"{'Deterministic controller' if reference else 'Deterministic policy'}, "
        f"seeds {', '.join(map(str, seeds))}, {seconds:g} s per rollout"
        + (f"; regenerate with `{command}`" if command else "") + ".",
        f"A run meets its goals when contact agreement >= {GOAL_CONTACT} over the whole horizon (steps after a fall "
        f"count as mismatches), |mean vx - command| <= {GOAL_VX} m/s after the first second, and it does not fall. "
        "`all-feet-down` is the agreement a controller that never lifts a foot would score on the same templates "
        "(the chance level); kappa is Cohen's kappa between desired and realized contact (undefined on stands); "
        "stance/swing recall are the shares of desired-down/desired-up cells realized so. Drift is measured after "
        "the first second (heading) and from the start (sideways, in the starting heading's frame).", "",
        "Suites: `paper` = the training generator's five gaits at each velocity plus the prompt's three examples "
        "(new draws per seed); `wide` = trot, pace and bound at T 10-30 and duty 0.4-0.6 at five velocities, the "
        "examples, stands with a lifted leg, a four-beat walk, a pronk, three-legged walks and limps "
        "(`saytap_eval/sim/benchmark/suites.py`). Dynamics presets: `saytap-eval simulate --dynamics list`.", "",
        "### Overview", "", _overview(frames), ""]
    weights = folder / "policy.pt"
    env = envelopes.beside(weights) if weights.is_file() and not reference else None
    if env is not None:
        parts += ["### Envelope", "", envelope_section(env, frames), ""]
    if skipped:
        parts += ["Not run: " + "; ".join(f"`{k}` ({v})" for k, v in skipped.items()) + ".", ""]
    goal_set = ISSUE19 if reference else ISSUE20 if student else ISSUE9
    goals = all_goals(frames, goal_set, teacher=teacher_shares() if student else None)
    if goals:
        parts += [f"### Goals of {goal_set.name}", "",
                  "Measured on the runs above (`saytap_eval/sim/benchmark/goals.py` says where "
                  "each is measured); the replayed experiment's goal is measured on model answers instead "
                  "(`bench/replay_controllers.py`).", "", goals_markdown(goals), ""]
    if reference:
        parts += [demands.shortfalls(frames), ""]
    if compare is not None:
        parts += [compare_cards(frames, compare), ""]
    for suite in SUITE_ORDER:
        df = frames.get((suite, "nominal"))
        if df is not None and len(df):
            parts += [f"### Suite `{suite}`, nominal dynamics", "", benchmark_tables(df), ""]
    for (suite, dyn), df in frames.items():
        if dyn != "nominal" and len(df):
            parts += [f"### Suite `{suite}`, dynamics `{dyn}` (by gait family)", "", _by_family(df), ""]
    (folder / "CARD.md").write_text("\n".join(parts))
    return folder / "CARD.md"


def _read_meta(folder: Path) -> dict:
    if not (folder / "policy.pt").exists():
        return {}

    return MLPPolicy(folder / "policy.pt").meta


def available_presets() -> tuple[list[str], dict[str, str]]:
    """Preset names that can run here, and those that cannot with the reason."""

    run, skipped = [], {}
    for name, p in ((n, get_preset(n)) for n in preset_names()):
        if p.model_source == "menagerie" and not os.environ.get("MENAGERIE_ROOT"):
            skipped[name] = "MENAGERIE_ROOT is not set"
        else:
            run.append(name)
    return run, skipped


def run_all(folder: Path, seeds: int = 2, seconds: float = 10.0, suites=SUITE_ORDER, presets=None,
            say=lambda msg: print(msg, flush=True), controller=None,
            first_seed: int = 0) -> tuple[dict[tuple[str, str], pd.DataFrame], dict[str, str]]:
    """Benchmark the folder's controller (or ``controller``) on every suite x preset for seeds
    ``first_seed`` .. ``seeds``-1; returns the frames and the skipped presets."""

    policy = controller if controller is not None else MLPPolicy(Path(folder) / "policy.pt")
    names, skipped = available_presets()
    if presets is not None:
        skipped = {k: v for k, v in skipped.items() if k in presets}
        names = [n for n in names if n in presets]
    frames = {}
    for dyn in names:
        t0 = time.perf_counter()
        got = run_suites(policy, tuple(suites), seeds, seconds, dynamics=dyn, first_seed=first_seed)
        for suite in suites:
            frames[(suite, dyn)] = got[suite]
        say(f"{dyn:<10} {sum(len(df) for df in got.values()):>5} runs ({', '.join(suites)}) in "
            f"{time.perf_counter() - t0:.0f} s")
    return frames, skipped


def kept_rows(folder: Path, seeds: int, seconds: float, suites, presets, error) -> tuple[dict, int]:
    """The folder's benchmark rows to keep for ``--add-seeds`` and the first seed still to run.

    Kept rows must cover seeds 0 .. k-1 for every suite x preset about to run, at the same horizon;
    anything else is an error (``error`` reports it and exits), so a card never mixes horizons or
    has holes in its seeds.
    """
    csv = Path(folder) / "benchmark.csv"
    if not csv.exists():
        error(f"--add-seeds: {csv} does not exist (run without --add-seeds first)")
    df = pd.read_csv(csv)
    if "seconds" in df and len(df) and set(df["seconds"].astype(float)) != {float(seconds)}:
        error(f"--add-seeds: {csv} was run for {sorted(set(df['seconds']))} s, not {seconds:g} s")
    names = presets or available_presets()[0]
    have = {(s, d): set(g["seed"].astype(int)) for (s, d), g in df.groupby(["suite", "dynamics"], sort=False)}
    firsts = set()
    for key in ((s, d) for s in suites for d in names):
        got = have.get(key, set())
        if got != set(range(len(got))):
            error(f"--add-seeds: {csv} has seeds {sorted(got)} for {key[0]} / {key[1]}; expected 0 .. k-1")
        firsts.add(len(got))
    if len(firsts) != 1:
        error(f"--add-seeds: {csv} has different seed counts per suite and preset ({sorted(firsts)}); rerun in full")
    first = firsts.pop()
    if first >= seeds:
        error(f"--add-seeds: {csv} already has {first} seed(s); give --seeds above that")
    kept = {(s, d): g.reset_index(drop=True) for (s, d), g in df.groupby(["suite", "dynamics"], sort=False)
            if s in suites and d in names}
    return kept, first


def rerun_command(folder, frames: dict[tuple[str, str], pd.DataFrame], seconds: float,
                  controller: str | None = None, compare=None) -> str:
    """The command that runs these rows again and writes this card: its seeds, suites and presets read
    from the rows, so a card grown by ``--add-seeds`` (a seed's cases do not depend on the others) or
    rebuilt by ``--from-csv`` names the whole run, not the call that wrote the text."""
    seeds = {int(s) for df in frames.values() for s in df["seed"].unique()}
    suites = [s for s in SUITE_ORDER if any(k[0] == s for k in frames)]
    presets = list(dict.fromkeys(d for _, d in frames))
    parts = ["python -m saytap_eval.sim.benchmark.card", str(folder)]
    parts += ["--controller", controller] if controller else []
    parts += ["--seeds", str(len(seeds))] + (["--seconds", f"{seconds:g}"] if seconds != 10.0 else [])
    parts += ["--suites", *suites] if suites != list(SUITE_ORDER) else []
    parts += ["--dynamics", *presets] if set(presets) != set(available_presets()[0]) else []
    parts += ["--compare", str(compare)] if compare else []
    return " ".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m saytap_eval.sim.benchmark.card", description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", help="the controller's folder (policy.pt, progress.csv; or the card's folder of --controller)")
    ap.add_argument("--controller", default=None, metavar="NAME",
                    help="a reference controller by name (mpc) instead of the folder's policy.pt")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--suites", nargs="+", choices=SUITE_ORDER, default=list(SUITE_ORDER))
    ap.add_argument("--dynamics", nargs="+", default=None, metavar="NAME", help="presets to run (default: all)")
    ap.add_argument("--from-csv", action="store_true", help="rebuild CARD.md from the folder's benchmark.csv")
    ap.add_argument("--add-seeds", action="store_true",
                    help="keep the folder's benchmark.csv rows and run only the seeds they lack (up to --seeds)")
    ap.add_argument("--compare", default=None, metavar="FOLDER",
                    help="show another controller's card beside this one, paired by run with McNemar's p (e.g. policy/paper)")
    args = ap.parse_args(argv)
    folder = Path(args.folder)
    reference = args.controller is not None
    if reference:
        from saytap_eval.sim.controllers.names import resolve_controller

        controller = resolve_controller(args.controller)
    elif not (folder / "policy.pt").exists():
        ap.error(f"{folder}: no policy.pt (give --controller NAME for a reference controller)")
    if args.from_csv:
        csv = folder / "benchmark.csv"
        df = pd.read_csv(csv) if csv.exists() else pd.DataFrame()
        if "suite" not in df or "dynamics" not in df:
            ap.error(f"{csv}: no per-rollout benchmark rows (suite, dynamics, ...) to rebuild from")
        frames = {(s, d): g.reset_index(drop=True) for (s, d), g in df.groupby(["suite", "dynamics"], sort=False)}
        args.seconds = float(df["seconds"].iloc[0]) if "seconds" in df else args.seconds
        # a preset the rows lack because it cannot run here is still named as not run
        skipped = {k: v for k, v in available_presets()[1].items() if k not in set(df["dynamics"])}
    else:
        unknown = [d for d in args.dynamics or [] if d not in preset_names()]
        if unknown:
            ap.error(f"unknown dynamics preset {', '.join(unknown)}; choose from {', '.join(preset_names())}")
        kept, first = (kept_rows(folder, args.seeds, args.seconds, args.suites, args.dynamics, ap.error)
                       if args.add_seeds else ({}, 0))
        frames, skipped = run_all(folder, args.seeds, args.seconds, args.suites, args.dynamics,
                                  controller=controller if reference else None, first_seed=first)
        frames = {k: pd.concat([kept[k], df], ignore_index=True) if k in kept else df for k, df in frames.items()}
    cmd = rerun_command(folder, frames, args.seconds, args.controller, args.compare)
    print(write_card(folder, frames, seconds=args.seconds, skipped=skipped, command=cmd,
                     compare=Path(args.compare) if args.compare else None, reference=reference))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
