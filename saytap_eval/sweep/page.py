"""The sweep report: ``index.html`` in the sweep folder, heatmaps of realized accuracy for every pair of
axes that vary (interface and kind count as axes), and a table of every cell's rows linking to the
cell's own report. jinja2 with autoescape; no scripts, fonts or styles from outside; the heatmaps are
coloured table cells, so the page needs no image and reads as text.
"""

from __future__ import annotations

import itertools
from importlib import resources
from pathlib import Path

import jinja2

from saytap_eval import __version__
from saytap_eval.sweep.summary import AXIS_COLUMNS

PAGE = "index.html"
_LOW, _HIGH = (247, 251, 255), (8, 48, 107)  # white to dark blue: 0 to 1


def _colour(v: float | None) -> tuple[str, str]:
    if v is None:
        return "#eeeeee", "#222222"
    t = min(1.0, max(0.0, float(v)))
    rgb = tuple(round(a + (b - a) * t) for a, b in zip(_LOW, _HIGH))
    return f"rgb({rgb[0]}, {rgb[1]}, {rgb[2]})", ("#ffffff" if t > 0.55 else "#222222")


def _mean(xs: list) -> float | None:
    xs = [float(x) for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def heat_axes(rows: list[dict]) -> list[str]:
    """The columns of ``rows`` that take more than one value: the heatmaps' axes."""
    return [c for c in [*AXIS_COLUMNS, "interface", "kind"] if len({str(r[c]) for r in rows}) > 1]


def heatmaps(rows: list[dict]) -> list[dict]:
    """One heatmap per pair of varying axes (a single varying axis: one column); cells are means."""
    axes = heat_axes(rows)
    pairs = list(itertools.combinations(axes, 2)) if len(axes) > 1 else [(axes[0], None)] if axes else []
    out = []
    for ra, ca in pairs:
        row_vals = list(dict.fromkeys(str(r[ra]) for r in rows))
        col_vals = list(dict.fromkeys(str(r[ca]) for r in rows)) if ca else ["all"]
        table = []
        for rv in row_vals:
            values = []
            for cv in col_vals:
                sel = [r for r in rows if str(r[ra]) == rv and (ca is None or str(r[ca]) == cv)]
                real = _mean([r["realized_accuracy"] for r in sel])
                bg, fg = _colour(real)
                values.append({"realized": real, "template": _mean([r["accuracy"] for r in sel]), "n": len(sel),
                               "bg": bg, "fg": fg})
            table.append({"label": rv, "squares": values})
        out.append({"row_axis": ra, "col_axis": ca or "(all)", "cols": col_vals, "rows": table})
    return out


def write_page(sweep: Path, rows: list[dict], n_cells: int, missing: list[str], source: str) -> Path:
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    template = resources.files("saytap_eval.sweep").joinpath("sweep.html.j2").read_text(encoding="utf-8")
    html = env.from_string(template).render(
        version=__version__, source=source, n_cells=n_cells, n_finished=n_cells - len(missing), missing=missing,
        heatmaps=heatmaps(rows), rows=rows, axes=AXIS_COLUMNS)
    page = Path(sweep) / PAGE
    tmp = page.with_name(page.name + ".tmp")
    tmp.write_text(html, encoding="utf-8")
    tmp.replace(page)
    return page
