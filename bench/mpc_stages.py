"""Per-control-step cost of the MPC controller: QP build, QP solve, leg control, and the rest.

python bench/mpc_stages.py [seconds]  (one process, one thread; a few templates of different families)
"""

from __future__ import annotations

import sys
import time


def main(seconds: float = 2.0) -> dict:
    """Time ``rollout`` on a small mixed batch; returns ms per control step by stage."""
    from saytap_eval.sim.controllers.mpc.rollout import rollout
    from saytap_eval.sim.patterns import build

    ts = [build("TROT", 26, 0.5, 0.5), build("PACE", 14, 0.5, 0.0), build("BOUND", 20, 0.4, 1.0),
          build("STAND_STILL", 26, 1.0), build("WALK", 26, 0.75, 0.5)]
    timing: dict = {}
    t0 = time.perf_counter()
    raw = rollout(ts, seconds, 0, None, timing=timing)
    wall = time.perf_counter() - t0
    steps = int(raw["steps"].sum())
    out = {k: 1e3 * timing[k] / steps for k in ("build", "solve", "legs")}
    out["total"] = 1e3 * wall / steps
    out["sim_and_other"] = out["total"] - out["build"] - out["solve"] - out["legs"]
    print(f"{steps} control steps, {len(ts)} templates x {seconds} s: " +
          ", ".join(f"{k} {v:.3f} ms" for k, v in out.items()) + " per control step")
    return out


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 2.0)
