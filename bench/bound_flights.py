"""Bounds as the training draws them, split by their longest flight: who falls where (issue 20).

The replay's student falls are landings after the long flights of fast bounds (``replay_falls.py``),
but the replay is the test set that picks the default. This asks the same question on the training
distribution instead: ``--draws`` bounds from ``patterns.sample("BOUND")`` (the wide ranges: T
10-30, duty 0.25-0.6, the velocities of the commands), split into those with a flight (no foot down)
longer than ``--long`` columns (default the teacher's ``max_flight``, 8: the flights it cuts) and the
rest, and for each controller the falls and the mean contact agreement of each group, and the falls
on the long ones at |v| >= 1 m/s (10 s, nominal, seed 0), then each controller's falls per velocity.

``--close-pairs`` draws instead from the corner of those ranges where the students fell and their
teacher did not (2026-12-24): T 22-28, duty 0.3-0.4, the rear pair at most a quarter cycle behind
the front one (``rear_shift`` from half the duty to 0.25: the pairs land close together and the
flight is about a third of the cycle), at 1, -1 or 0.5 m/s; about 1 in 230 of the wide bounds.

Usage::

    python bench/bound_flights.py --policy 8r=bench/students/dagger-keep-ppo-fitmf8-8r/policy.pt \\
        --policy v4=policy/v4/policy.pt [--reference] [--draws 120] [--draw-seed 5] [--close-pairs]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import named_policies  # noqa: E402


def longest_flight(pattern: np.ndarray) -> int:
    """The longest run of columns with no foot down, the cycle read as a loop (T for an all-flight pattern)."""
    flight = ~np.asarray(pattern).any(axis=0)
    if flight.all():
        return int(flight.size)
    best = run = 0
    for up in np.concatenate([flight, flight]):  # twice round: a flight across the cycle's end counts whole
        run = run + 1 if up else 0
        best = max(best, run)
    return int(best)


def draws(n: int, seed: int) -> list:
    """``n`` training-draw bounds (``patterns.sample``) from ``default_rng(seed)``."""
    from saytap_eval.sim import patterns

    rng = np.random.default_rng(seed)
    return [patterns.sample("BOUND", rng) for _ in range(n)]


def close_pairs(n: int, seed: int) -> list:
    """``n`` bounds of the ``--close-pairs`` corner (module docstring) from ``default_rng(seed)``."""
    from saytap_eval.sim import patterns

    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        T, duty = int(rng.integers(22, 29)), float(rng.uniform(0.3, 0.4))
        v = float(rng.choice([1.0, -1.0, 0.5]))
        out.append(patterns.build("BOUND", T, duty, v, rear_shift=float(rng.uniform(0.5 * duty, 0.25))))
    return out


def by_velocity(name: str, fell: np.ndarray, velocities: np.ndarray) -> str:
    """``name``'s falls per commanded velocity, fastest forward first."""
    parts = [f"{v:+g} m/s {int(fell[velocities == v].sum())} of {int((velocities == v).sum())}"
             for v in sorted(set(velocities.tolist()), reverse=True)]
    return f"- {name}: falls by velocity: {', '.join(parts)}"


def row(name: str, fell: np.ndarray, agreement: np.ndarray, long_: np.ndarray, fast: np.ndarray) -> str:
    """One controller's table row: falls and mean agreement of the long-flight and the other bounds."""
    def share(mask):
        return f"{int(fell[mask].sum())} of {int(mask.sum())}"

    def mean(mask):
        return f"{agreement[mask].mean():.3f}" if mask.any() else "-"
    return (f"| {name} | {share(long_)} | {share(long_ & fast)} | {mean(long_)} | {share(~long_)} | "
            f"{mean(~long_)} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=POLICY_PT")
    ap.add_argument("--reference", action="store_true", help="walk the bounds with the reference (mpc) too (minutes)")
    ap.add_argument("--draws", type=int, default=120, help="bounds drawn (default 120)")
    ap.add_argument("--draw-seed", type=int, default=5, help="the draws' seed (default 5)")
    ap.add_argument("--close-pairs", action="store_true",
                    help="draw from the corner the students fell in (T 22-28, duty 0.3-0.4, pairs close; docstring)")
    ap.add_argument("--long", type=int, default=None, metavar="K",
                    help="a flight longer than K columns is long (default the reference's max_flight)")
    a = ap.parse_args(argv)
    policies = named_policies(a.policy, ap.error)
    if not policies and not a.reference:
        ap.error("give at least one --policy NAME=POLICY_PT or --reference")
    if not 1 <= a.draws <= 5000:
        ap.error("--draws N: 1 to 5000")
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    k = MPCParams().max_flight if a.long is None else a.long
    if k < 1:
        ap.error("--long K: K is at least 1 column")
    ts = (close_pairs if a.close_pairs else draws)(a.draws, a.draw_seed)
    long_ = np.array([longest_flight(t.pattern) > k for t in ts])
    fast = np.array([abs(t.velocity) >= 1.0 for t in ts])
    what = "close-pair" if a.close_pairs else "training-draw"
    print(f"{a.draws} {what} bounds (seed {a.draw_seed}): {int(long_.sum())} with a flight longer than {k} "
          f"columns ({int((long_ & fast).sum())} of them at |v| >= 1 m/s); 10 s, nominal, seed 0\n")
    print("| controller | falls, long flights | falls, long at 1 m/s | agreement, long | falls, the rest | "
          "agreement, the rest |")
    print("|---|---|---|---|---|---|")
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import simulate

    controllers = [(name, lambda p=path: MLPPolicy(p)) for name, path in policies.items()]
    if a.reference:
        from saytap_eval.sim.controllers.names import resolve_controller

        controllers.append(("mpc (reference)", lambda: resolve_controller("mpc")))
    velocities, counts = np.array([t.velocity for t in ts]), []
    for name, make in controllers:
        got = simulate(ts, make(), 10.0, 0)
        fell = np.array([r.fell for r in got])
        agreement = np.array([r.contact_agreement for r in got])
        print(row(name, fell, agreement, long_, fast), flush=True)
        counts.append(by_velocity(name, fell, velocities))
    print("\n".join(["", *counts]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
