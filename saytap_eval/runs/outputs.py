"""A finished run's summary and tables (written through :mod:`saytap_eval.runs.folder`), and the
comparison of a summary with a baseline."""

from __future__ import annotations

from pathlib import Path

from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.runs.folder import write_summary, write_tables, write_trials
from saytap_eval.runs.summary import per_command, scores_frame, summarize

TOLERANCE = 1e-9


def write_outputs(out: Path, records: list[dict], provenance: dict) -> dict:
    order = {name: i for i, name in enumerate(interface_names())}
    records = sorted(records, key=lambda r: (order.get(r["interface"], 99), r["command"], r["trial"]))
    df = scores_frame(records)
    write_tables(out, df, per_command(df))
    summary = dict(summarize(df), provenance=provenance)
    if any(r.get("sim") for r in records):
        write_trials(out, records)  # the closed-loop results, nested in each trial record
    write_summary(out, summary)
    return summary


def compare_baseline(summary: dict, baseline: dict) -> tuple[list[str], list[str]]:
    """Differences between a summary and a stored baseline.

    Returns (fell, moved): ``fell`` lists accuracies below the baseline, ``moved`` every other
    change (higher accuracy, changed noanswer rate, missing interface or command).
    """
    fell, moved = [], []
    for iface, b in baseline["interfaces"].items():
        s = summary["interfaces"].get(iface)
        if s is None:
            moved.append(f"interface {iface} is missing from this run")
            continue
        for kind in ("basic", "extended"):
            for field in ("accuracy", "noanswer_rate"):
                old, new = b[kind][field], s[kind][field]
                if old != new and (old is None or new is None or abs(old - new) > TOLERANCE):
                    msg = f"{iface} {kind} {field}: baseline {old} -> now {new}"
                    (fell if field == "accuracy" and new is not None and old is not None and new < old else moved).append(msg)
        for cid, bc in b["per_command"].items():
            sc = s["per_command"].get(cid)
            if sc is None:
                moved.append(f"{iface} command {cid} is missing from this run")
            elif abs(sc["accuracy"] - bc["accuracy"]) > TOLERANCE:
                msg = f"{iface} command {cid} accuracy: baseline {bc['accuracy']} -> now {sc['accuracy']}"
                (fell if sc["accuracy"] < bc["accuracy"] else moved).append(msg)
    return fell, moved


def baseline_body(summary: dict) -> dict:
    """The part of a summary a baseline keeps (no provenance, no timestamps)."""
    return {"interfaces": summary["interfaces"]}
