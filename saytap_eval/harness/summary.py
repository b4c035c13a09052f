"""Scores and summary of a run (pandas): accuracy per command and interface, overall accuracy with a
95% interval clustered by command, and the noanswer rate shown apart from accuracy.

The paper's 25 basic commands (comparable with its Figure 5) and the 5 extended ones are
summarised apart. Trials that failed in the tool (status=error) are counted, not scored.
"""

from __future__ import annotations

import math

import pandas as pd

from ..commands import get_command

Z95 = 1.959964


def clustered_interval(df: pd.DataFrame) -> tuple[float, float, float]:
    """Mean of ``correct`` and its 95% interval with a cluster-robust SE (clusters: commands)."""
    if df.empty:
        return (math.nan, math.nan, math.nan)
    y = df["correct"].astype(float)
    p = float(y.mean())
    clusters = df.assign(r=y - p).groupby("command")["r"].sum()
    C, N = len(clusters), len(df)
    if C < 2:
        return (p, math.nan, math.nan)
    se = math.sqrt(C / (C - 1) * float((clusters ** 2).sum())) / N
    return (p, max(0.0, p - Z95 * se), min(1.0, p + Z95 * se))


def scores_frame(records: list[dict]) -> pd.DataFrame:
    """One row per scored trial."""
    rows = []
    for r in records:
        rows.append({"interface": r["interface"], "command": r["command"], "trial": r["trial"],
                     "kind": get_command(r["command"]).kind, "status": r["status"], "verdict": r.get("verdict"),
                     "correct": r.get("verdict") == "correct", "noanswer": r.get("verdict") == "noanswer",
                     **_sim_columns(r.get("sim"))})
    return pd.DataFrame(rows, columns=COLUMNS)


SIM_COLUMNS = ["sim_status", "fell", "contact_agreement", "contact_FL", "contact_FR", "contact_RL", "contact_RR",
               "mean_vx", "vx_error"]
REALIZED_COLUMNS = ["realized_verdict", "realized_reason", "realized_template", "realized_velocity", "realized_mean_vx"]
SIM_COLUMNS += REALIZED_COLUMNS  # what the robot did, judged by the command's checker (saytap_eval/realized.py)
# chance-corrected contact metrics, falls and drift (saytap_eval/sim/metrics.py; issue 8)
METRIC_COLUMNS = ["chance_agreement", "contact_kappa", "stance_recall", "swing_recall", "fall_time_s",
                  "heading_drift_deg", "lateral_drift_m", "dynamics"]
SIM_COLUMNS += METRIC_COLUMNS
COLUMNS = ["interface", "command", "trial", "kind", "status", "verdict", "correct", "noanswer"] + SIM_COLUMNS


def _sim_columns(sim: dict | None) -> dict:
    if not sim:
        return {}
    per = sim["contact_agreement_per_foot"]
    return {"sim_status": sim["status"], "fell": sim["fell"], "contact_agreement": sim["contact_agreement"],
            **{f"contact_{f}": per[f] for f in ("FL", "FR", "RL", "RR")}, "mean_vx": sim["mean_vx"],
            "vx_error": sim["vx_error"], **{k: sim.get(k) for k in REALIZED_COLUMNS + METRIC_COLUMNS},
            "realized_template": " ".join(sim["realized_template"]) if sim.get("realized_template") else None}


def closed_loop(df: pd.DataFrame) -> dict | None:
    """Closed-loop figures over accepted (correct) trials and over every executed trial.

    Agreement comes with its chance level (an all-feet-down controller on the same templates), Cohen's
    kappa (mean over trials where it is defined: not on stands) and the stance/swing recalls.
    """
    ran = df[df["sim_status"].notna()]
    if ran.empty:
        return None

    def mean(d: pd.DataFrame, col: str, absolute: bool = False) -> float | None:
        if col not in d or not len(d):
            return None
        x = pd.to_numeric(d[col], errors="coerce")
        return _num(float((x.abs() if absolute else x).mean()))

    def stats(d: pd.DataFrame) -> dict:
        return {"executed": int(len(d)), "contact_agreement": mean(d, "contact_agreement"),
                "chance_agreement": mean(d, "chance_agreement"), "contact_kappa": mean(d, "contact_kappa"),
                "stance_recall": mean(d, "stance_recall"), "swing_recall": mean(d, "swing_recall"),
                "vx_error": mean(d, "vx_error"), "abs_heading_drift_deg": mean(d, "heading_drift_deg", True),
                "abs_lateral_drift_m": mean(d, "lateral_drift_m", True),
                "falls": int(d["fell"].astype(bool).sum())}

    return {"accepted": stats(ran[ran["correct"]]), "all": stats(ran)}


def per_command(df: pd.DataFrame) -> pd.DataFrame:
    ok = df[df["status"] == "ok"]
    g = ok.groupby(["interface", "command", "kind"])
    return g.agg(trials=("correct", "size"), accuracy=("correct", "mean"), noanswer_rate=("noanswer", "mean")).reset_index()


def summarize(df: pd.DataFrame) -> dict:
    """The summary.json body: per interface, per kind (basic/extended), per command."""
    out: dict = {"interfaces": {}}
    for iface, d in df.groupby("interface", sort=False):
        scored = d[d["status"] == "ok"]
        entry: dict = {"trials": int(len(d)), "errors": int((d["status"] != "ok").sum())}
        for kind in ("basic", "extended"):
            k = scored[scored["kind"] == kind]
            acc, lo, hi = clustered_interval(k)
            entry[kind] = {"trials": int(len(k)), "accuracy": _num(acc), "ci95": [_num(lo), _num(hi)],
                           "noanswer_rate": _num(float(k["noanswer"].mean()) if len(k) else math.nan)}
        entry["per_command"] = {
            str(int(c)): {"accuracy": _num(float(g["correct"].mean())), "noanswer_rate": _num(float(g["noanswer"].mean())),
                          "trials": int(len(g))}
            for c, g in scored.groupby("command")}
        cl = closed_loop(scored)
        if cl is not None:
            entry["closed_loop"] = cl
            for kind in ("basic", "extended"):
                entry[kind].update(realized_accuracy(scored[scored["kind"] == kind]))
            for c, g in scored.groupby("command"):
                sub = closed_loop(g)
                entry["per_command"][str(int(c))]["realized_accuracy"] = realized_accuracy(g)["realized_accuracy"]
                if sub is not None:
                    entry["per_command"][str(int(c))]["closed_loop"] = sub["all"]
        out["interfaces"][iface] = entry
    return out


def realized_accuracy(df: pd.DataFrame) -> dict:
    """Share of trials whose realized motion passes the command's checker, with the same clustered interval.

    A trial that did not parse (never executed) or fell counts as a failure (saytap_eval/realized.py).
    """
    acc, lo, hi = clustered_interval(df.assign(correct=df["realized_verdict"] == "correct"))
    return {"realized_accuracy": _num(acc), "realized_ci95": [_num(lo), _num(hi)]}


def _num(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(float(x), 4)


def format_table(summary: dict) -> str:
    """The summary as a plain-text table for the terminal."""
    lines = [f"{'interface':<10} {'basic acc':>9} {'95% CI':>15} {'realized':>8} {'95% CI':>15} {'noanswer':>8} "
             f"{'extended':>8} {'ext real':>8} {'errors':>6} {'sim contact':>11} {'vx err':>6} {'falls':>7}"]
    for iface, e in summary["interfaces"].items():
        b, x = e["basic"], e["extended"]
        fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        span = lambda c: "-" if not c or c[0] is None else f"[{c[0]:.3f}, {c[1]:.3f}]"  # noqa: E731
        ci, real = span(b["ci95"]), f"{fmt(b.get('realized_accuracy')):>8} {span(b.get('realized_ci95')):>15}"
        lines.append(f"{iface:<10} {fmt(b['accuracy']):>9} {ci:>15} {real} {fmt(b['noanswer_rate']):>8} "
                     f"{fmt(x['accuracy']):>8} {fmt(x.get('realized_accuracy')):>8} {e['errors']:>6}" + _closed_loop_cells(e.get("closed_loop")))
    return "\n".join(lines)


def _closed_loop_cells(cl: dict | None) -> str:
    if not cl:
        return f" {'-':>11} {'-':>6} {'-':>7}"
    a = cl["all"]
    fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
    return f" {fmt(a['contact_agreement']):>11} {fmt(a['vx_error']):>6} {str(a['falls']) + '/' + str(a['executed']):>7}"
