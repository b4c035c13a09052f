"""Where the distillation's teacher falls on the student's training distribution (issue 20).

The teacher (``sim/train/teacher.py``: the reference MPC's joint targets, held for a control step)
drives every robot of one distillation environment (``DistillConfig.sim``: the ``wide`` distribution,
paper share 0.4, dynamics randomization with pushes) for ``--steps`` control steps. Each finished
episode is counted under its gait family and its robot's dynamics variant (latency, joint damping,
friction, nominal or randomized), and the share that ended in a fall is printed per group. A label
is only as good as the controller that gives it: a group where the teacher falls often is one
where its labels teach falling.

Usage::

    python bench/teacher_falls.py --steps 2400 [--max-latency 4] [--teacher-friction MU] [--teacher-latency robot|L]
        [--teacher-set FIELD=VALUE] [--no-teacher-fit] [--seed 4242]
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import add_teacher_options, one_thread, teacher_settings  # noqa: E402


def episodes(steps: int, seed: int, max_latency: int | None, teacher=None) -> list[dict]:
    """One row per finished episode: family, fell, and its robot's dynamics variant.

    ``teacher``: ``TeacherSettings`` (None: distill's default teacher, ``default_config().teacher``).
    """
    from saytap_eval.sim.env import A1Env
    from saytap_eval.sim.train.distill import default_config

    d = default_config()
    sim = replace(d.sim, seed=seed)
    if max_latency is not None:
        sim = replace(sim, randomization=replace(sim.randomization, max_latency_substeps=max_latency))
    env = A1Env(sim)
    teacher = (teacher or d.teacher).build(sim.obs)
    teacher.bind(env)
    obs, _ = env.observe()
    rows = []
    for _ in range(steps):
        family = [env.families[g] for g in env.gait]  # before the step: a finished episode resets
        variant = [env._variants[k] for k in env.model_idx]
        obs, _, _, done, info = env.step(teacher.act(obs))
        for i in np.flatnonzero(done):
            v = variant[i]
            rows.append({"family": family[i], "fell": bool(info["fell"][i]), "nominal": v.name == "nominal",
                         "latency": v.latency_substeps, "damping": (v.joint_damping or (0.0, 0.0, 0.0))[2],
                         "friction": v.friction})
    return rows


def _group(r: dict, by: str) -> str:
    if by == "dynamics":
        return "nominal" if r["nominal"] else "randomized"
    if by == "latency (substeps)":
        return "nominal" if r["nominal"] else str(r["latency"])
    if by == "thigh/calf damping":
        return "nominal" if r["nominal"] else ("<= 0.5" if r["damping"] <= 0.5 else "0.5-1.5" if r["damping"] <= 1.5
                                                 else "> 1.5")
    if by == "friction":
        return "nominal" if r["nominal"] else ("< 0.5" if r["friction"] < 0.5 else "0.5-0.8" if r["friction"] < 0.8
                                                 else ">= 0.8")
    return r[by]


def table(rows: list[dict], by: str) -> str:
    """Markdown: falls / episodes per group."""
    counts = defaultdict(lambda: [0, 0])
    for r in rows:
        c = counts[_group(r, by)]
        c[0] += r["fell"]
        c[1] += 1
    lines = [f"| {by} | falls / episodes | share |", "|---|---|---|"]
    for k, (f, n) in sorted(counts.items()):
        lines.append(f"| {k} | {f} / {n} | {f / n:.2f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=2400, help="control steps of the 32 robots (2400: 48 s)")
    ap.add_argument("--seed", type=int, default=4242)
    ap.add_argument("--max-latency", type=int, default=None, help="randomized latency bound (default: the config's 4)")
    add_teacher_options(ap)
    a = ap.parse_args()
    teacher = teacher_settings(a, ap.error)
    with one_thread():
        rows = episodes(a.steps, a.seed, a.max_latency, teacher)
    fell = sum(r["fell"] for r in rows)
    print(f"{len(rows)} episodes, {fell} falls ({fell / max(1, len(rows)):.2f}); seed {a.seed}, {a.steps} steps\n")
    for by in ("dynamics", "latency (substeps)", "thigh/calf damping", "friction", "family"):
        print(table(rows, by), end="\n\n")


if __name__ == "__main__":
    main()
