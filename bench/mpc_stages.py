"""Cost of the reference controller (issue 19): ms per control step by stage, and its rollouts per
second against the learned controller's on the same templates (ratios; not a timed test).

    python bench/mpc_stages.py [--seconds 2] [--templates 5]

Stages (one process, one BLAS thread): QP build (numpy condensing), QP solve (proxsuite), leg
control (Jacobians, swing and stance torques at the physics rate) and the rest (MuJoCo stepping,
sensors). The learned controller (the default) runs the same templates in one ``mujoco.rollout``
batch; the ratio says how much dearer a reference rollout is. The main job's budget is derived from
the measured rate: ms per control step x 500 steps x templates.
"""

from __future__ import annotations

import argparse
import time


def main(seconds: float = 2.0, n: int = 5) -> dict:
    from saytap_eval.sim.controllers.mpc.rollout import rollout
    from saytap_eval.sim.controllers.names import resolve_controller
    from saytap_eval.sim.patterns import build
    from saytap_eval.sim.rollout import simulate

    mix = [build("TROT", 26, 0.5, 0.5), build("PACE", 14, 0.5, 0.0), build("BOUND", 20, 0.4, 1.0),
           build("STAND_STILL", 26, 1.0), build("WALK", 26, 0.75, 0.5)]
    ts = (mix * (n // len(mix) + 1))[:n]
    timing: dict = {}
    t0 = time.perf_counter()
    raw = rollout(ts, seconds, 0, None, timing=timing)
    mpc_wall = time.perf_counter() - t0
    steps = int(raw["steps"].sum())
    out = {k: 1e3 * timing[k] / steps for k in ("build", "solve", "legs")}
    out["total"] = 1e3 * mpc_wall / steps
    out["sim_and_other"] = out["total"] - out["build"] - out["solve"] - out["legs"]
    learned = resolve_controller()
    t0 = time.perf_counter()
    simulate(ts, learned, seconds=seconds)
    mlp_wall = time.perf_counter() - t0
    print(f"{steps} control steps, {len(ts)} templates x {seconds:g} s, one process:")
    print("  reference ms per control step: " + ", ".join(f"{k} {v:.2f}" for k, v in out.items()))
    print(f"  shares of a step: build {out['build'] / out['total']:.0%}, solve {out['solve'] / out['total']:.0%}, "
          f"legs {out['legs'] / out['total']:.0%}, the rest {out['sim_and_other'] / out['total']:.0%}")
    print(f"  rollouts per second: reference {len(ts) / mpc_wall:.2f}, learned {len(ts) / mlp_wall:.2f} "
          f"(ratio learned / reference {mpc_wall / mlp_wall:.1f}x)")
    per = out["total"] * 500 / 1e3
    print(f"  projected: 150 templates x 10 s = {150 * per / 60:.1f} min on one process, "
          f"{150 * per / 120:.1f} min on two (goal <= 5 min)")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--templates", type=int, default=5)
    a = ap.parse_args()
    main(a.seconds, a.templates)
