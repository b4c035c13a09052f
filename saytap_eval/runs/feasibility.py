"""The reference controller's columns of a run's summary: was it the model or the robot? (issue 19).

Per interface, over the checker-accepted trials that the reference walked
(``saytap_eval.experiment.feasibility``): the share of accepted templates the reference walks in a
way the command's checker accepts (per trial and per distinct template), realized accuracy with
the reference beside the default controller's (a rejected answer counts as a failure for both, so
the reference's figure is what a controller that walks every walkable template would score), and
how many trials each feasibility label has.
"""

from __future__ import annotations

import math

import pandas as pd

LABELS = ("walked", "controller_failed", "unwalkable", "declined")


def _num(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(float(x), 4)


def reference_summary(scored: pd.DataFrame, interval) -> dict | None:
    """The summary's ``reference`` block of one interface, or None when the reference did not run.

    Args:
        scored: the interface's scored trials (the scores frame's rows with status ok).
        interval: ``runs.summary.clustered_interval`` (mean and 95% interval clustered by command).
    """
    if "feasibility" not in scored or not scored["feasibility"].notna().any():
        return None
    accepted = scored[scored["correct"] & scored["feasibility"].notna()]
    walks = accepted["reference_verdict"] == "correct"
    out: dict = {"accepted_trials": int(len(accepted)), "reference_walks": int(walks.sum()),
                 "feasible_share": _num(float(walks.mean())) if len(accepted) else None,
                 "feasible_share_distinct": _num(float(walks.groupby(accepted["template_key"]).max().mean()))
                 if len(accepted) else None,
                 "labels": {k: int((accepted["feasibility"] == k).sum()) for k in LABELS}}
    for kind in ("basic", "extended"):
        k = scored[scored["kind"] == kind]
        if not len(k):
            continue
        ok = k.assign(correct=k["correct"] & (k["reference_verdict"] == "correct"))
        acc, lo, hi = interval(ok)
        out[kind] = {"realized_accuracy": _num(acc), "realized_ci95": [_num(lo), _num(hi)]}
    return out


def format_reference(summary: dict) -> str:
    """The terminal's feasibility table: accepted templates the reference walks, realized accuracy
    with the default controller and with the reference, and the labels."""
    rows = [(name, e["reference"], e.get("basic", {})) for name, e in summary.get("interfaces", {}).items()
            if e.get("reference")]
    if not rows:
        return ""
    fmt = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
    lines = [f"{'interface':<10} {'feasible':>8} {'distinct':>8} {'realized':>8} {'ref real':>8} "
             f"{'walked':>6} {'ctl fail':>8} {'unwalk':>6} {'declined':>8}"]
    for name, ref, basic in rows:
        lab = ref["labels"]
        lines.append(f"{name:<10} {fmt(ref['feasible_share']):>8} {fmt(ref['feasible_share_distinct']):>8} "
                     f"{fmt(basic.get('realized_accuracy')):>8} {fmt(ref.get('basic', {}).get('realized_accuracy')):>8} "
                     f"{lab['walked']:>6} {lab['controller_failed']:>8} {lab['unwalkable']:>6} {lab.get('declined', 0):>8}")
    return "\n".join(lines)
