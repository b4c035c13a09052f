"""The controller benchmark: a suite of templates (``suites.py``), several seeds, one batched rollout
per seed, and tables of what the controller realizes.

A run meets its goals when contact agreement >= 0.9 over the whole horizon, |mean vx - command|
<= 0.1 m/s after the first second, and the robot did not fall. Agreement is always shown beside
the chance level (what an all-feet-down controller scores on the same templates) and Cohen's
kappa, because agreement alone rewards standing: all-feet-down scores 1.0 on a stand and about
0.57 on a trot.
"""

from __future__ import annotations

import pandas as pd

from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim.benchmark.suites import cases
from saytap_eval.sim.controllers.base import Policy
from saytap_eval.sim.rollout import simulate

GOAL_CONTACT, GOAL_VX = 0.9, 0.1
DEFAULT_SEEDS = {"paper": 3, "wide": 1}
METRICS = ("contact_agreement", "chance_agreement", "contact_kappa", "stance_recall", "swing_recall", "mean_vx",
           "vx_error", "heading_drift_deg", "lateral_drift_m", "fall_time_s", "steps", "fell", "status")


def declined(df: pd.DataFrame) -> pd.Series:
    """Per run: stood on by the controller's envelope (``declined`` names the cell; empty or NaN: walked)."""
    if "declined" not in df:
        return pd.Series(False, index=df.index)
    return df["declined"].map(lambda c: isinstance(c, str) and c != "")


def goals_met(df: pd.DataFrame) -> pd.Series:
    """Per run: agreement, velocity and no-fall goals all met (a missing velocity error fails)."""
    vx_ok = df["vx_error"].astype(float).le(GOAL_VX)  # NaN compares False
    return df["contact_agreement"].ge(GOAL_CONTACT) & vx_ok & ~df["fell"].astype(bool)


def run_benchmark(policy: Policy, suite: str = "paper", seeds: int = 3, seconds: float = 10.0,
                  dynamics=None) -> pd.DataFrame:
    """One row per (case, seed) with every metric of ``SimResult`` and whether the goals are met."""
    return run_suites(policy, (suite,), seeds, seconds, dynamics)[suite]


def run_suites(policy: Policy, suites=("paper", "wide"), seeds: int = 3, seconds: float = 10.0,
               dynamics=None, first_seed: int = 0) -> dict[str, pd.DataFrame]:
    """``run_benchmark`` for several suites, all of a seed's templates in one batched rollout.

    A template's numbers do not depend on its batch (the initial-state noise and pushes are seeded per
    template), so batching the suites together only saves the per-step overhead of small batches.
    Seeds ``first_seed`` .. ``seeds``-1 are run (a seed's cases do not depend on the others), so a
    card can add seeds to the rows it has.
    """
    dyn_name = dyn.resolve(dynamics).name
    per_suite = {s: cases(s, seeds) for s in suites}
    rows: dict[str, list] = {s: [] for s in suites}
    for seed in range(first_seed, seeds):  # one batch per seed: the simulator seed sets the initial-state noise
        sub = [(s, c) for s in suites for c in per_suite[s] if c.seed == seed]
        results = simulate([c.template for _, c in sub], policy, seconds=seconds, seed=seed, dynamics=dynamics)
        for (s, c), r in zip(sub, results):
            d = r.as_dict()
            rows[s].append({"suite": s, "dynamics": dyn_name, "family": c.family, "case": c.name, "T": c.T,
                            "duty": c.duty, "velocity": c.velocity, "seed": seed, "seconds": seconds,
                            **{k: d[k] for k in METRICS}, "declined": d["declined"] or ""})
    out = {}
    for s in suites:
        df = pd.DataFrame(rows[s])
        for k in METRICS[:-3] + ("duty",):  # None (undefined) -> NaN, so that means skip it
            df[k] = df[k].astype(float)
        df["goals_met"] = goals_met(df)
        out[s] = df
    return out


def _agg(df: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    d = df.assign(abs_heading=df["heading_drift_deg"].astype(float).abs(),
                  abs_lateral=df["lateral_drift_m"].astype(float).abs())
    return d.groupby(by, sort=False).agg(
        runs=("fell", "size"), met=("goals_met", "mean"), agreement=("contact_agreement", "mean"),
        chance=("chance_agreement", "mean"), kappa=("contact_kappa", "mean"), stance=("stance_recall", "mean"),
        swing=("swing_recall", "mean"), vx_err=("vx_error", "mean"), heading=("abs_heading", "mean"),
        lateral=("abs_lateral", "mean"), falls=("fell", "sum"))


HEAD = ("| goals met | agreement | all-feet-down | kappa | stance recall | swing recall | mean vx error (m/s) "
        "| mean abs heading drift (deg) | mean abs sideways drift (m) | falls / runs |")


def _cells(r) -> str:
    def f(x, fmt=".3f"):
        return "-" if x != x else format(x, fmt)  # NaN: undefined (kappa on stands, no velocity after a fall)

    return (f"{r.met:.0%} | {f(r.agreement)} | {f(r.chance)} | {f(r.kappa)} | {f(r.stance)} | {f(r.swing)} | "
            f"{f(r.vx_err)} | {f(r.heading, '.1f')} | {f(r.lateral, '.2f')} | {int(r.falls)}/{int(r.runs)} |")


def _table(df: pd.DataFrame, by: list[str], labels: list[str]) -> list[str]:
    lines = ["| " + " | ".join(labels) + " " + HEAD, "|" + "---|" * (len(labels) + 10)]
    for key, r in _agg(df, by).iterrows():
        key = key if isinstance(key, tuple) else (key,)
        lines.append("| " + " | ".join(f"{k:g}" if isinstance(k, float) else str(k) for k in key) + " | " + _cells(r))
    return lines


def _total(df: pd.DataFrame, width: int) -> str:
    r = _agg(df.assign(_all="all"), ["_all"]).iloc[0]
    return "| **all** " + "| " * (width - 1) + "| " + _cells(r)


def benchmark_tables(df: pd.DataFrame) -> str:
    """Markdown: by gait family, by T (stepping gaits), and per case and velocity, each with a total row."""
    suite = df["suite"].iloc[0] if len(df) else "?"
    dyn = df["dynamics"].iloc[0] if len(df) else "?"
    seeds = df["seed"].nunique() if len(df) else 0
    share = float(df["goals_met"].mean()) if len(df) else float("nan")
    out = [f"Suite `{suite}`, dynamics `{dyn}`, {seeds} seed(s), {len(df)} runs: {share:.0%} meet all goals "
           f"(agreement >= {GOAL_CONTACT}, |vx error| <= {GOAL_VX} m/s, no fall).", "",
           "By gait family:", ""]
    out += _table(df, ["family"], ["family"]) + [_total(df, 1), ""]
    stepping = df[df["family"].isin(["TROT", "PACE", "BOUND"])]
    if len(stepping):
        out += ["By cycle length T (trot, pace, bound):", ""]
        out += _table(stepping.sort_values("T", kind="stable"), ["T"], ["T"]) + [""]
    out += ["By case and velocity:", ""]
    out += _table(df, ["case", "velocity"], ["case", "v (m/s)"]) + [_total(df, 2)]
    return "\n".join(out)


def summary_row(df: pd.DataFrame) -> dict:
    """One line per (suite, dynamics) for the card's overview."""
    r = _agg(df.assign(_all="all"), ["_all"]).iloc[0]
    vals = {"goals_met": r.met, "agreement": r.agreement, "chance": r.chance, "kappa": r.kappa, "stance_recall": r.stance,
            "swing_recall": r.swing, "vx_error": r.vx_err, "abs_heading_deg": r.heading, "abs_lateral_m": r.lateral}
    return {"suite": df["suite"].iloc[0], "dynamics": df["dynamics"].iloc[0], "runs": int(r.runs),
            **{k: float(v) for k, v in vals.items()}, "falls": int(r.falls)}
