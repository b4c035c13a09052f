"""Which training draws would ``distill --teacher-decline`` label standing still? (issue 20)

``--teacher-decline`` has the teacher walk each episode's template alone on the nominal robot for an
episode (``MPCTeacher._screen``: the reference's rollout with the teacher's params, seed 0) and label
the episodes it falls on as a stand. This draws ``--draws`` templates of every ``wide`` family as
the training draws them (``patterns.sample``), walks them the same way and prints, per family, how
many the teacher falls on, by commanded speed: the share of each family's episodes whose labels
become a stand, and so what a declining student is taught to refuse. ``--list`` adds every draw the
teacher fell on: its cycle, its longest flight (no foot down, the cycle read as a loop) and the step
of the fall.

Usage::

    python bench/teacher_declines.py [--draws 60] [--draw-seed 11] [--seconds 8] [--family PRONK ...]
        [distill's --teacher-* options] [--processes 2] [--list]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import add_teacher_options, teacher_settings  # noqa: E402
from bound_flights import longest_flight  # noqa: E402

from saytap_eval.sim.a1 import CONTROL_DT  # noqa: E402


def falls_by_family(families, draws: int, draw_seed: int, seconds: float, params, processes: int) -> list[dict]:
    """Per family: the draws, the teacher's falls and the falls per |velocity| (one rng for all
    families, in the order given, as ``--draw-seed`` fixes them)."""
    from saytap_eval.sim import patterns
    from saytap_eval.sim.controllers.mpc.rollout import rollout

    rng = np.random.default_rng(draw_seed)
    rows = []
    for fam in families:
        temps = [patterns.sample(fam, rng) for _ in range(draws)]
        raw = rollout(temps, seconds, 0, params=params, processes=processes)
        fell = raw["status"] != "ok"
        speed = np.abs([t.velocity for t in temps])
        by = {float(s): (int(fell[speed == s].sum()), int((speed == s).sum())) for s in np.unique(speed)}
        fallen = [(t, int(k)) for t, f, k in zip(temps, fell, raw["steps"]) if f]
        rows.append({"family": fam, "draws": draws, "falls": int(fell.sum()), "by_speed": by, "fallen": fallen})
    return rows


def fallen_lines(row: dict) -> list[str]:
    """One line per draw of ``row`` the teacher fell on (``--list``)."""
    return [f"- {row['family']} T {t.pattern.shape[1]}, v {t.velocity:+g} m/s, longest flight {longest_flight(t.pattern)} "
            f"columns ({CONTROL_DT * longest_flight(t.pattern):.2f} s): fell at step {k}" for t, k in row["fallen"]]


def main(argv: list[str] | None = None) -> int:
    from saytap_eval.sim import patterns

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--draws", type=int, default=60, help="templates per family (default 60)")
    ap.add_argument("--draw-seed", type=int, default=11)
    ap.add_argument("--seconds", type=float, default=8.0, help="the screen's length (default 8: distill's episode)")
    ap.add_argument("--family", action="append", default=[], metavar="NAME",
                    help=f"only these families (repeatable; default every moving one of {', '.join(patterns.WIDE_FAMILIES)})")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--list", action="store_true", help="also list every draw the teacher fell on")
    add_teacher_options(ap)
    a = ap.parse_args(argv)
    if a.draws < 1 or not 0 < a.seconds <= 600 or a.processes < 1:
        ap.error("--draws and --processes are at least 1, --seconds in (0, 600]")
    unknown = [f for f in a.family if f.upper() not in patterns.WIDE_FAMILIES]
    if unknown:
        ap.error(f"unknown family {', '.join(unknown)}; choose from {', '.join(patterns.WIDE_FAMILIES)}")
    families = [f.upper() for f in a.family] or [f for f in patterns.WIDE_FAMILIES if f not in patterns.STANDS]
    params = teacher_settings(a, ap.error).params()
    t0 = time.time()
    print(f"the teacher alone on {a.draws} training draws per family, nominal, {a.seconds:g} s, seed 0 "
          f"(draw seed {a.draw_seed})\n")
    print("| family | draws | teacher falls (declined) | by commanded speed |")
    print("|---|---|---|---|")
    listed = []
    for r in falls_by_family(families, a.draws, a.draw_seed, a.seconds, params, a.processes):
        by = ", ".join(f"{s:g} m/s {f} of {n}" for s, (f, n) in r["by_speed"].items())
        print(f"| {r['family']} | {r['draws']} | {r['falls']} ({100 * r['falls'] / r['draws']:.0f}%) | {by} |", flush=True)
        listed += fallen_lines(r) if a.list else []
    print("\n".join([""] + listed) if listed else "")
    print(f"\n{time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
