"""``sweep.csv``: one row per cell, interface and kind of command, read from each cell's summary.json.

Each row carries the cell's axis values (model, interfaces, answer_format, controller, dynamics,
seed, commands, trials), the interface and the kind (``basic``: the paper's 25 commands,
``extended``: the 5 others; a kind the cell has no commands of is left out), then the template
accuracy (the checker's verdict on the answer) and the realized accuracy (the checker's verdict on
what the robot did) with their 95% intervals clustered by command, as in each run's summary.
"""

from __future__ import annotations

import csv
from pathlib import Path

from saytap_eval.runs.folder import SUMMARY, read_summary
from saytap_eval.sweep.cell import cell_dir, report_dir
from saytap_eval.sweep.grid import AXES, AXIS_COLUMN, Cell

CSV = "sweep.csv"
AXIS_COLUMNS = [AXIS_COLUMN[a] for a in AXES]
COLUMNS = ["cell", *AXIS_COLUMNS, "interface", "kind", "trials_scored", "accuracy", "accuracy_lo", "accuracy_hi",
           "realized_accuracy", "realized_lo", "realized_hi", "realized_accuracy_distinct", "noanswer_rate",
           "executed", "falls", "contact_agreement", "contact_kappa", "errors", "report"]


def _span(v) -> tuple:
    return (v[0], v[1]) if isinstance(v, list) and len(v) == 2 else (None, None)


def cell_rows(sweep: Path, cell: Cell) -> list[dict]:
    """The rows of one finished cell (none when it has no summary yet)."""
    folder = cell_dir(sweep, cell.name)
    if not (folder / SUMMARY).exists():
        return []
    summary = read_summary(folder)
    page = report_dir(sweep, cell.name) / "index.html"
    rows = []
    for iface, e in summary["interfaces"].items():
        cl = (e.get("closed_loop") or {}).get("all") or {}
        for kind in ("basic", "extended"):
            k = e.get(kind) or {}
            if not k.get("trials"):
                continue
            lo, hi = _span(k.get("ci95"))
            rlo, rhi = _span(k.get("realized_ci95"))
            rows.append({"cell": cell.name, **{c: cell.axes[c] for c in AXIS_COLUMNS}, "interface": iface,
                         "kind": kind, "trials_scored": k.get("trials"), "accuracy": k.get("accuracy"),
                         "accuracy_lo": lo, "accuracy_hi": hi, "realized_accuracy": k.get("realized_accuracy"),
                         "realized_lo": rlo, "realized_hi": rhi,
                         "realized_accuracy_distinct": k.get("realized_accuracy_distinct"),
                         "noanswer_rate": k.get("noanswer_rate"), "executed": cl.get("executed"),
                         "falls": cl.get("falls"), "contact_agreement": cl.get("contact_agreement"),
                         "contact_kappa": cl.get("contact_kappa"), "errors": e.get("errors"),
                         "report": str(page.relative_to(sweep)) if page.exists() else None})
    return rows


def sweep_rows(sweep: Path, cells: list[Cell]) -> list[dict]:
    return [row for cell in cells for row in cell_rows(sweep, cell)]


def write_csv(sweep: Path, rows: list[dict]) -> Path:
    path = Path(sweep) / CSV
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in COLUMNS})
    tmp.replace(path)
    return path
