"""Distilled students at an equal teacher-label budget, beside the PPO controller (issue 20, item 2).

Benchmarks each controller on the ``paper`` and ``wide`` suites (nominal, and the ``push`` preset
on ``wide``) with the same seeds and rollout length, and prints one markdown row per controller:
the share of runs meeting the goals, agreement and falls, with the ratio of the wide suite's goal
share to the first controller's. The replayed experiment is ``bench/replay_controllers.py``.

Usage::

    python bench/distill_ablation.py --seeds 1 --policy v4=policy/v4/policy.pt \\
        --policy dagger=policy/v5/policy.pt --policy bc=runs/distill-bc/policy.pt
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import named_policies  # noqa: E402

from saytap_eval.sim.benchmark.run import run_suites
from saytap_eval.sim.controllers.policy import MLPPolicy


def measure(policy, seeds: int, seconds: float) -> dict:
    t0 = time.perf_counter()
    nominal = run_suites(policy, ("paper", "wide"), seeds, seconds)
    push = run_suites(policy, ("wide",), seeds, seconds, dynamics="push")["wide"]
    paper, wide = nominal["paper"], nominal["wide"]
    fam = wide.groupby("family")["goals_met"].mean()
    return {"paper_goals": paper["goals_met"].mean(), "paper_agreement": paper["contact_agreement"].mean(),
            "paper_falls": f"{int(paper['fell'].sum())}/{len(paper)}", "wide_goals": wide["goals_met"].mean(),
            "wide_agreement": wide["contact_agreement"].mean(), "wide_falls": f"{int(wide['fell'].sum())}/{len(wide)}",
            "worst_family": f"{fam.min():.0%} ({fam.idxmin()})", "push_goals": push["goals_met"].mean(),
            "push_falls": f"{int(push['fell'].sum())}/{len(push)}", "seconds": time.perf_counter() - t0}


def markdown(rows: dict[str, dict], labels: dict[str, str]) -> str:
    first = next(iter(rows.values()))["wide_goals"]
    lines = ["| controller | teacher labels | paper goals met | paper agreement | paper falls | wide goals met | "
             "x first | wide agreement | wide falls | lowest wide family | push goals met | push falls |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in rows.items():
        ratio = f"{r['wide_goals'] / first:.2f}" if first else "-"
        lines.append(f"| {name} | {labels.get(name, '-')} | {r['paper_goals']:.0%} | {r['paper_agreement']:.3f} | "
                     f"{r['paper_falls']} | {r['wide_goals']:.0%} | {ratio} | {r['wide_agreement']:.3f} | "
                     f"{r['wide_falls']} | {r['worst_family']} | {r['push_goals']:.0%} | {r['push_falls']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python bench/distill_ablation.py", description=__doc__.split("\n")[0])
    ap.add_argument("--policy", action="append", required=True, metavar="NAME=POLICY_PT",
                    help="a controller (repeat; the first is the one ratios divide by)")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args(argv)
    rows, labels = {}, {}
    for name, path in named_policies(args.policy, ap.error).items():
        policy = MLPPolicy(path)
        start = policy.meta.get("init_from") or {}
        if policy.meta.get("labels"):
            labels[name] = f"{policy.meta['labels']:,} ({policy.meta.get('rounds')} rounds)"
        elif start.get("labels"):  # a fine-tune of a student: its labels, plus PPO's own steps
            labels[name] = f"{start['labels']:,} + PPO {policy.meta.get('env_steps', 0):,} steps"
        rows[name] = measure(policy, args.seeds, args.seconds)
        print(f"{name}: {rows[name]['seconds']:.0f} s", flush=True)
    print(f"\n{args.seeds} seed(s) x {args.seconds:g} s; paper and wide suites nominal, wide under push.\n")
    print(markdown(rows, labels))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
