"""Batched ``simulate`` versus one process per template (prints a ratio; not a timed test).

Writes N templates of the wide suite (``saytap_eval/sim/benchmark/suites.py``, in the SayTap answer format)
into a temporary folder, then times

1. one process: ``saytap-eval simulate --template DIR --json`` (all N in one batched rollout), and
2. one process per template: ``saytap-eval simulate --template FILE --json``, for ``--single``
   of them (default 5), extrapolated linearly to N (each process pays the same start-up:
   Python, torch, mujoco, the model and the policy, then a one-robot rollout).

Both include process start-up, as a user would see it; the batched run is timed before and after
the single runs and averaged. Reported: rollouts per second of each, and their ratio. Example:
``nice -n 19 python bench/simulate_bench.py --templates 100 --seconds 10``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def write_templates(folder: Path, n: int) -> list[Path]:
    from saytap_eval.language.constants import SAYTAP_FOOT_ORDER
    from saytap_eval.sim.benchmark.suites import wide_cases

    cs = wide_cases(0)
    step = max(1, len(cs) // n)
    picked = (cs[::step] + cs)[:n]  # spread over families, T and velocities
    paths = []
    for k, c in enumerate(picked):
        p = folder / f"{k:04d}.txt"
        rows = "\n".join(f"{f}: {r}" for f, r in zip(SAYTAP_FOOT_ORDER, c.template.rows()))
        p.write_text(f"Output: {c.velocity}\n{rows}\n")
        paths.append(p)
    return paths


def cli() -> list[str]:
    exe = shutil.which("saytap-eval", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "saytap_eval"]


def timed(args: list[str]) -> float:
    t0 = time.perf_counter()
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(args)} failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--templates", type=int, default=100)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--single", type=int, default=5, help="one-process runs actually timed (extrapolated to --templates)")
    args = ap.parse_args()
    base = cli() + ["simulate", "--json", "--seconds", f"{args.seconds:g}", "--template"]
    with tempfile.TemporaryDirectory() as d:
        paths = write_templates(Path(d), args.templates)
        first = timed(base + [d])
        k = min(args.single, len(paths))
        singles = [timed(base + [str(p)]) for p in paths[:k]]
        batched = (first + timed(base + [d])) / 2  # before and after the single runs: load drifts on a shared machine
    per = sum(singles) / len(singles)
    one_each = per * args.templates
    n = args.templates
    print(f"{n} templates x {args.seconds:g} s (wide suite), process start-up included")
    print(f"batched, one process:      {batched:8.1f} s   {n / batched:7.2f} rollouts/s")
    print(f"one process per template:  {one_each:8.1f} s   {n / one_each:7.2f} rollouts/s"
          f"   ({k} timed, {per:.1f} s each, extrapolated to {n})")
    print(f"ratio (batched / one each): {one_each / batched:.1f}x")


if __name__ == "__main__":
    main()
