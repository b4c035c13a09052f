"""A finished run's summary and tables (written through :mod:`saytap_eval.runs.folder`), and the
comparison of a summary with a baseline."""

from __future__ import annotations

from pathlib import Path

from saytap_eval.errors import UsageError
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.runs.folder import write_summary, write_tables, write_trials
from saytap_eval.runs.jsonio import read_json
from saytap_eval.runs.summary import per_command, scores_frame, summarize

TOLERANCE = 1e-9


def write_outputs(out: Path, records: list[dict], provenance: dict, controller_settings: dict | None = None) -> dict:
    """Write the run's summary and tables (and its records, after a closed loop); the summary.

    ``controller_settings``: {settings_id: settings} of the controllers whose records name their
    settings by id (the reference MPC's ``settings_id``), kept as the summary's ``controller_settings``.
    """
    order = {name: i for i, name in enumerate(interface_names())}
    records = sorted(records, key=lambda r: (order.get(r["interface"], 99), r["command"], r["trial"]))
    df = scores_frame(records)
    write_tables(out, df, per_command(df))
    summary = dict(summarize(df), provenance=provenance)
    if controller_settings:
        summary["controller_settings"] = controller_settings
    if any(r.get("sim") for r in records):
        write_trials(out, records)  # the closed-loop results, nested in each trial record
    write_summary(out, summary)
    return summary


def _number(v) -> bool:
    return v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))


def baseline_problem(body) -> str | None:
    """What makes ``body`` not a baseline (the shape :func:`compare_baseline` reads), or None."""
    if not isinstance(body, dict) or not isinstance(body.get("interfaces"), dict):
        return "no 'interfaces' object"
    for iface, b in body["interfaces"].items():
        if not isinstance(b, dict):
            return f"interface {iface!r} is not an object"
        for kind in ("basic", "extended"):
            part = b.get(kind)
            if not isinstance(part, dict) or not all(_number(part.get(f)) for f in ("accuracy", "noanswer_rate")):
                return f"interface {iface!r}: '{kind}' needs numbers 'accuracy' and 'noanswer_rate'"
        pc = b.get("per_command")
        if not isinstance(pc, dict) or not all(isinstance(c, dict) and isinstance(c.get("accuracy"), (int, float))
                                               and not isinstance(c.get("accuracy"), bool) for c in pc.values()):
            return f"interface {iface!r}: 'per_command' needs an object with a number 'accuracy' per command"
    return None


def read_baseline(path: Path, flag: str = "--baseline") -> dict:
    """A baseline file, checked whole (encoding, JSON, nesting, size and shape): UsageError naming it."""
    body = read_json(Path(path), "a baseline (write one with --write-baseline)", UsageError)
    problem = baseline_problem(body)
    if problem:
        raise UsageError(f"{flag} {path}: not a baseline ({problem}); write one with --write-baseline")
    return body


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
