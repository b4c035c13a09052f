"""The controller benchmark: every generator gait at every velocity that makes sense, plus the
three example templates of the prompt, several seeds each (issue goal: contact agreement >= 0.9,
|mean vx - command| <= 0.1 m/s, no falls in 10 s)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..constants import VELOCITIES
from ..generator import generate
from ..interfaces.ours import EXAMPLES
from ..template import Template
from .evaluate import simulate
from .policy import Policy

GOAL_CONTACT, GOAL_VX = 0.9, 0.1


def cases(seeds: int) -> list[tuple[str, float, int, Template]]:
    out = []
    for seed in range(seeds):
        rng = np.random.default_rng(1000 + seed)
        for gait in ("TROT", "PACE", "BOUND"):
            for v in VELOCITIES:
                out.append((gait, v, seed, generate(gait, rng, v)))
        for gait in ("STAND_STILL", "STAND_3LEGS"):
            out.append((gait, 0.0, seed, generate(gait, rng, 0.0)))
        for ex in EXAMPLES:
            rows = [ex["rows"][f] for f in ("FL", "FR", "RL", "RR")]
            out.append((f"example: {ex['input']}", ex["velocity"], seed, Template.from_rows(rows, ex["velocity"])))
    return out


def run_benchmark(policy: Policy, seeds: int = 3, seconds: float = 10.0) -> pd.DataFrame:
    cs = cases(seeds)
    rows = []
    # one batch per seed: the simulator seed changes the initial joint noise
    for seed in range(seeds):
        sub = [c for c in cs if c[2] == seed]
        for (name, v, s, t), r in zip(sub, simulate([c[3] for c in sub], policy, seconds=seconds, seed=seed)):
            rows.append({"case": name, "velocity": v, "seed": s, "contact_agreement": r.contact_agreement,
                         "vx_error": r.vx_error, "mean_vx": r.mean_vx, "fell": r.fell, "status": r.status})
    return pd.DataFrame(rows)


def benchmark_table(df: pd.DataFrame) -> str:
    """Markdown table per (case, velocity), with whether each goal is met."""
    g = df.groupby(["case", "velocity"], sort=False).agg(
        contact=("contact_agreement", "mean"), vx_err=("vx_error", "mean"), falls=("fell", "sum"), runs=("fell", "size"))
    lines = ["| case | v (m/s) | contact agreement | mean vx error (m/s) | falls / runs | goals met |",
             "|---|---|---|---|---|---|"]
    for (case, v), r in g.iterrows():
        met = r.contact >= GOAL_CONTACT and (r.vx_err == r.vx_err and r.vx_err <= GOAL_VX) and r.falls == 0
        err = "-" if r.vx_err != r.vx_err else f"{r.vx_err:.3f}"
        lines.append(f"| {case} | {v:g} | {r.contact:.3f} | {err} | {int(r.falls)}/{int(r.runs)} | {'yes' if met else 'no'} |")
    tot = df.agg({"contact_agreement": "mean", "vx_error": "mean", "fell": "sum"})
    lines.append(f"| **all** | | {tot['contact_agreement']:.3f} | {tot['vx_error']:.3f} | {int(tot['fell'])}/{len(df)} | |")
    return "\n".join(lines)
