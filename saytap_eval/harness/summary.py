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
                     "correct": r.get("verdict") == "correct", "noanswer": r.get("verdict") == "noanswer"})
    return pd.DataFrame(rows, columns=["interface", "command", "trial", "kind", "status", "verdict", "correct", "noanswer"])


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
        out["interfaces"][iface] = entry
    return out


def _num(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(float(x), 4)


def format_table(summary: dict) -> str:
    """The summary as a plain-text table for the terminal."""
    lines = [f"{'interface':<10} {'basic acc':>9} {'95% CI':>15} {'noanswer':>8} {'extended':>8} {'errors':>6}"]
    for iface, e in summary["interfaces"].items():
        b, x = e["basic"], e["extended"]
        ci = "-" if b["ci95"][0] is None else f"[{b['ci95'][0]:.3f}, {b['ci95'][1]:.3f}]"
        fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        lines.append(f"{iface:<10} {fmt(b['accuracy']):>9} {ci:>15} {fmt(b['noanswer_rate']):>8} "
                     f"{fmt(x['accuracy']):>8} {e['errors']:>6}")
    return "\n".join(lines)
