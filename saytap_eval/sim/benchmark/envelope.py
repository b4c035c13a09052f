"""Write a learned controller's envelope from its own falls on training draws, and its card section (issue 20).

The controller walks ``draws`` templates of every moving ``wide`` family, drawn as the training
draws them (``patterns.sample``, one rng over the families in order, seed ``draw_seed``), on the
nominal robot for ``seconds`` with its envelope ignored; the falls per cell
(``controllers/envelope.py``) and the rule give the declined cells. The same walk on new draws
(``check_seed``), once without the envelope and once with it (the declined draws walk their
stands), is the envelope's check, written into the file: falls without and with the envelope, how
many draws it declines and how many of those fell standing, so a reader sees what the envelope does
on templates it was not read from. Usage::

    python -m saytap_eval.sim.benchmark.envelope POLICY_DIR [--draws 120] [--draw-seed 11]
        [--check-seed 12] [--seconds 10] [--fall-bound 0.02] [--novelty-quantile Q]

POLICY_DIR holds ``policy.pt``; ``envelope.json`` is written beside it (about 3 minutes on two cores).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from saytap_eval.sim.controllers import envelope as E
from saytap_eval.sim.controllers import novelty as N


@dataclass(frozen=True)
class EnvelopeConfig:
    """How an envelope is measured (``default_config()``; overrides make a copy with ``replace``).

    Attributes:
        draws: templates per moving ``wide`` family (8 families: 960 draws).
        draw_seed: the draws the counts are read from.
        check_seed: the new draws of the check.
        seconds: the walk (10 s: the replayed experiment's and the card's horizon).
        fall_bound: the rule's share (issue 20: falls <= 2% on every preset).
        z: the Wilson interval's quantile (1.96: 95%).
        novelty_quantile: when set, a template farther from every fit draw of its speed band than
            this quantile of the check draws' distances is declined too (``controllers/novelty.py``;
            None: off, the default).
    """

    draws: int = 120
    draw_seed: int = 11
    check_seed: int = 12
    seconds: float = 10.0
    fall_bound: float = 0.02
    z: float = 1.96
    novelty_quantile: float | None = None


def default_config() -> EnvelopeConfig:
    return EnvelopeConfig()


def training_families(n: int) -> list[str]:
    """The family of each of ``training_draws(n, seed)``, in order."""
    from saytap_eval.sim import patterns

    return [f for f in patterns.WIDE_FAMILIES if f not in patterns.STANDS for _ in range(n)]


def training_draws(n: int, seed: int) -> list:
    """``n`` draws of every moving ``wide`` family, family by family, from ``default_rng(seed)``."""
    from saytap_eval.sim import patterns

    rng = np.random.default_rng(seed)
    return [patterns.sample(f, rng) for f in training_families(n)]


def fall_sources(templates: list, families: list[str], fell) -> dict[str, dict[str, int]]:
    """Per cell name, the draws that fell there by family and signed velocity (``"WALK at -1 m/s": 4``,
    most first): a cell is named by what a controller sees, a band of |v| and a shape, so that which
    gaits and which direction fell in it is said apart (the card's reader, and the next fix, need it)."""
    by: dict[str, Counter] = {}
    for t, f, down in zip(templates, families, np.asarray(fell, dtype=bool)):
        if down:
            by.setdefault(E.cell(t.pattern, t.velocity).name, Counter())[f"{f} at {t.velocity:g} m/s"] += 1
    return {c: dict(sorted(n.items(), key=lambda kv: (-kv[1], kv[0]))) for c, n in sorted(by.items())}


def cell_falls(templates: list, fell) -> dict:
    """cell -> (falls, draws), cells sorted."""
    cells = [E.cell(t.pattern, t.velocity) for t in templates]
    n, f = Counter(cells), Counter(c for c, down in zip(cells, np.asarray(fell, dtype=bool)) if down)
    return {c: (f[c], n[c]) for c in sorted(n)}


def check(plain: dict, enveloped: dict) -> dict:
    """The check's counts from two rollouts of the same draws: without the envelope and with it."""
    fell = plain["status"] != "ok"
    dec = np.asarray(enveloped["declined"]) != ""
    return {"draws": len(fell), "falls": int(fell.sum()), "declined": int(dec.sum()),
            "falls_with_envelope": int((enveloped["status"] != "ok").sum()),
            "declined_fell": int(((enveloped["status"] != "ok") & dec).sum())}


def measure(weights: Path, cfg: EnvelopeConfig | None = None, say=print) -> E.Envelope:
    """The envelope of the controller in ``weights``: counts on the draws, the rule, the check on new draws."""
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import rollout

    cfg = cfg or default_config()
    policy = MLPPolicy(weights, envelope=False)  # its own falls, not those of an envelope it may have
    t0 = time.time()
    fit = training_draws(cfg.draws, cfg.draw_seed)
    fell = rollout(fit, policy, cfg.seconds, 0)["status"] != "ok"
    counts = cell_falls(fit, fell)
    lengths = [t.T for t in fit]
    env = E.Envelope(counts, cfg.fall_bound, cfg.z, E.sha256(weights), t_range=(min(lengths), max(lengths)))
    new = training_draws(cfg.draws, cfg.check_seed)
    if cfg.novelty_quantile is not None:  # the threshold from new draws' distances to the fit draws
        env = replace(env, novelty_draws=tuple((E.speed_band(t.velocity), N.pack(N.grid(t.pattern))) for t in fit))
        gaps = [env.distance(t) for t in new]
        env = replace(env, novelty_threshold=round(float(np.quantile(gaps, cfg.novelty_quantile)), 6))
    say(f"envelope: {len(fit)} draws walked in {time.time() - t0:.0f} s; declines {len(env.declined)} cells "
        f"and what the draws never hold" + (f"; novelty over {env.novelty_threshold:.3f}" if env.novelty_draws else ""))
    plain = rollout(new, policy, cfg.seconds, 0)
    # the envelope at work before it is written: the declined draws walk their stands
    got = check(plain, rollout(new, MLPPolicy(weights, envelope=env), cfg.seconds, 0))
    source = {"draws_per_family": cfg.draws, "draw_seed": cfg.draw_seed, "seconds": cfg.seconds, "dynamics": "nominal",
              "sim_seed": 0, "config": asdict(cfg),
              "command": command(Path(weights).parent, cfg),
              "falls_by_family": fall_sources(fit, training_families(cfg.draws), fell)}
    return replace(env, source=source, check={"draw_seed": cfg.check_seed, **got})


def command(folder: Path, cfg: EnvelopeConfig) -> str:
    """The command line that writes this envelope again (the options that differ from the defaults)."""
    d, opts = default_config(), []
    for name in ("draws", "draw_seed", "check_seed", "seconds", "fall_bound", "novelty_quantile"):
        if getattr(cfg, name) != getattr(d, name):
            opts.append(f"--{name.replace('_', '-')} {getattr(cfg, name):g}")
    return " ".join(["python -m saytap_eval.sim.benchmark.envelope", str(folder), *opts])


def section(env: E.Envelope, frames: dict) -> str:
    """The card's envelope section: the declined cells with their counts, the check, declines per preset."""
    from saytap_eval.sim.benchmark.run import declined

    lines = [f"This controller has an envelope (`envelope.json`, written by `{env.source.get('command', '?')}`): it "
             f"stands instead of walking a template of a cell where it fell, on {env.source.get('draws_per_family')} "
             f"training draws per moving `wide` family, more often than {env.fall_bound:.0%} with 95% confidence "
             "(Wilson lower bound), and on a template the draws never hold (a cell with no draw, or a cycle "
             f"outside their T {_t_range(env)})"
             + (f", or one farther than {env.novelty_threshold:.3f} from every draw of its speed band (the "
                f"{env.source.get('config', {}).get('novelty_quantile', '?')} quantile of new draws' distances, "
                "`controllers/novelty.py`)" if env.novelty_threshold is not None else "")
             + ". A declined run is neither a fall nor a met goal.", "",
             "| declined cell | falls / draws |", "|---|---|"]
    lines += [f"| {c.name} | {env.counts[c][0]} / {env.counts[c][1]} |" for c in sorted(env.declined)] or ["| none | |"]
    ck = env.check
    if ck:
        lines += ["", f"On {ck['draws']} new draws (seed {ck['draw_seed']}) it falls on {ck['falls']} without the "
                      f"envelope and {ck['falls_with_envelope']} with it, declining {ck['declined']}"
                      + (f" ({ck['declined_fell']} of them fell standing)." if ck.get("declined_fell") else ".")]
    lines += ["", "| suite | dynamics | runs | declined |", "|---|---|---|---|"]
    lines += [f"| {s} | {d} | {len(df)} | {int(declined(df).sum())} |" for (s, d), df in frames.items() if len(df)]
    return "\n".join(lines)


def _t_range(env: E.Envelope) -> str:
    return f"{env.t_range[0]}-{env.t_range[1]}" if env.t_range else "range (unknown: none declined for it)"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folder", type=Path, help="a learned controller's folder (policy.pt)")
    d = default_config()
    ap.add_argument("--draws", type=int, default=d.draws)
    ap.add_argument("--draw-seed", type=int, default=d.draw_seed)
    ap.add_argument("--check-seed", type=int, default=d.check_seed)
    ap.add_argument("--seconds", type=float, default=d.seconds)
    ap.add_argument("--fall-bound", type=float, default=d.fall_bound)
    ap.add_argument("--novelty-quantile", type=float, default=d.novelty_quantile, metavar="Q",
                    help="also decline templates farther from every training draw than this quantile of new draws' "
                         "distances (e.g. 0.99; default off)")
    a = ap.parse_args(argv)
    if not (a.folder / "policy.pt").is_file():
        ap.error(f"{a.folder}: no policy.pt there")
    if a.draws < 1 or not 0 < a.seconds <= 600 or not 0 < a.fall_bound < 1 or a.draw_seed == a.check_seed:
        ap.error("--draws >= 1, --seconds in (0, 600], --fall-bound in (0, 1), and the two seeds differ")
    if a.novelty_quantile is not None and not 0 < a.novelty_quantile <= 1:
        ap.error("--novelty-quantile is a quantile in (0, 1]")
    import torch

    torch.set_num_threads(1)
    cfg = replace(d, draws=a.draws, draw_seed=a.draw_seed, check_seed=a.check_seed, seconds=a.seconds,
                  fall_bound=a.fall_bound, novelty_quantile=a.novelty_quantile)
    env = measure(a.folder / "policy.pt", cfg)
    path = env.write(a.folder)
    for c in sorted(env.counts):
        f, n = env.counts[c]
        by = env.source["falls_by_family"].get(c.name, {})
        print(f"{c.name:<48} {f:>3} / {n:<3} lower {E.wilson_lower(f, n, env.z):.3f}"
              + ("  declined" if c in env.declined else "")
              + (f"  ({', '.join(f'{k} {v}' for k, v in by.items())})" if by else ""))
    print(f"draws' T: {_t_range(env)}; check on new draws: {env.check}")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
