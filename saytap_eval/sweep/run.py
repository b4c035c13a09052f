"""A whole sweep: check every cell, run the unfinished ones, write ``sweep.csv`` and the sweep report.

::

    from saytap_eval.sweep.grid import load_grid
    from saytap_eval.sweep.run import run_sweep

    result = run_sweep(load_grid("bench/sweeps/example.toml"), "results/sweeps/example", jobs=2)
    print(result.csv, result.page, result.failed)

The sweep folder holds ``sweep.json`` (the grid and its cells), ``cells/<name>/`` (run folders),
``reports/<name>/`` (their reports), ``logs/<name>.log``, ``sweep.csv`` and ``index.html``. A rerun
of the same grid skips finished cells and resumes half-finished ones; a cell whose folder holds a
run of another configuration is refused before any work.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from saytap_eval.errors import UsageError
from saytap_eval.runs.folder import LOCK, RunLock
from saytap_eval.sweep.cell import DONE, PARTIAL, SWEEP_FILE, cell_dir, cell_state, report_dir
from saytap_eval.sweep.executors import EXECUTORS, check_ray, run_local, run_ray
from saytap_eval.sweep.grid import Cell, Grid, cells
from saytap_eval.sweep.page import write_page
from saytap_eval.sweep.summary import sweep_rows, write_csv

SWEEP_MARKER = "saytap-eval sweep"


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did.

    Attributes:
        out: the sweep folder.
        cells: every cell of the grid.
        results: one result per cell that was given to an executor (``status``: done, skipped,
            failed, lost), in the order they finished.
        skipped: cells that were finished before this sweep started.
        csv: ``sweep.csv``; page: the sweep report.
        failed: results of cells that failed or were lost (a rerun redoes them).
    """

    out: Path
    cells: list[Cell]
    results: list[dict] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    csv: Path | None = None
    page: Path | None = None

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.results if r["status"] in ("failed", "lost")]


def check_sweep_out(out: Path) -> None:
    """A sweep folder is missing, empty, or one a sweep wrote (its ``sweep.json``)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: is a file, not a folder")
    if out.is_dir():
        entries = [p.name for p in out.iterdir() if p.name != LOCK]
        if entries and not (out / SWEEP_FILE).is_file():
            raise UsageError(f"--out {out}: the folder is not empty and is not a sweep folder (holds "
                             f"{', '.join(sorted(entries)[:3])}); refusing to write into it")
        if (out / SWEEP_FILE).is_file():
            try:
                ok = json.loads((out / SWEEP_FILE).read_text(encoding="utf-8")).get("tool") == SWEEP_MARKER
            except (OSError, ValueError, AttributeError):
                ok = False
            if not ok:
                raise UsageError(f"--out {out}: its {SWEEP_FILE} was not written by saytap-eval sweep")


def plan(grid: Grid, out: Path) -> list[tuple[Cell, str]]:
    """Every cell with its state (todo, partial, done); cells whose folders cannot be used are refused
    together, in one message, before any work."""
    states, problems = [], []
    for cell in cells(grid):
        try:
            states.append((cell, cell_state(cell, cell_dir(out, cell.name))))
        except UsageError as exc:
            problems.append(str(exc))
    if problems:
        more = f" (and {len(problems) - 3} more)" if len(problems) > 3 else ""
        raise UsageError("; ".join(problems[:3]) + more)
    return states


def run_sweep(grid: Grid, out: str | Path, executor: str = "local", jobs: int | None = 1, ray_address: str | None = None,
              retries: int = 0, say: Callable[[str], None] | None = None) -> SweepResult:
    """Run the grid's unfinished cells and write the sweep's CSV and report.

    ``jobs``: cells at once with the local executor; the CPUs of a local Ray this call starts
    (None: all of them); ignored when Ray is already initialized or ``ray_address`` is given.

    Raises:
        UsageError: a bad executor or folder, or cells whose folders hold something else.
        MissingExtra: ``executor="ray"`` without Ray installed (exit 3).
    """
    say = say or (lambda *a: None)
    if executor not in EXECUTORS:
        raise UsageError(f"--executor {executor!r}: use {' or '.join(EXECUTORS)}")
    if jobs is not None and jobs < 1:
        raise UsageError("--jobs must be at least 1")
    if executor == "local" and jobs is None:
        jobs = 1
    if executor == "ray":
        check_ray()
    elif ray_address:
        raise UsageError("--ray-address needs --executor ray")
    out = Path(out).absolute()
    check_sweep_out(out)
    out.mkdir(parents=True, exist_ok=True)
    with RunLock(out):  # one sweep at a time writes this folder (cells have their own locks too)
        states = plan(grid, out)
        all_cells = [c for c, _ in states]
        _write_sweep_file(out, grid, all_cells)
        skipped = [c.name for c, s in states if s == DONE and (not c.report or
                                                                 (report_dir(out, c.name) / "index.html").exists())]
        work = [c for c, _ in states if c.name not in skipped]
        partial = sum(1 for _, s in states if s == PARTIAL)
        say(f"sweep {out}: {len(all_cells)} cells; {len(skipped)} finished already, {partial} to resume, "
            f"{len(work) - partial} to run ({executor}{', ' + str(jobs) + ' at once' if executor == 'local' else ''})")
        done = [0]

        def report(res: dict) -> None:
            done[0] += 1
            line = f"[{done[0]}/{len(work)}] {res['status']:<7} {res['name']}"
            if res.get("seconds") is not None:
                line += f" ({res['seconds']:.1f} s)"
            if res.get("error"):
                line += f": {res['error']}"
            say(line)

        specs = [c.to_dict() for c in work]
        if executor == "local":
            results = run_local(specs, out, jobs=jobs, retries=retries, report=report) if specs else []
        else:
            results = run_ray(specs, out, address=ray_address, jobs=jobs, retries=retries, report=report) if specs else []
        rows = sweep_rows(out, all_cells)
        csv = write_csv(out, rows)
        finished = {r["cell"] for r in rows}
        missing = [c.name for c in all_cells if c.name not in finished]
        page = write_page(out, rows, len(all_cells), missing, grid.source)
    say(f"sweep.csv: {csv}")
    say(f"sweep report: {page}")
    return SweepResult(out, all_cells, results, skipped, csv, page)


def _write_sweep_file(out: Path, grid: Grid, all_cells: list[Cell]) -> None:
    body = {"tool": SWEEP_MARKER, "grid": grid.to_dict(), "cells": [c.to_dict() for c in all_cells]}
    tmp = out / (SWEEP_FILE + ".tmp")
    tmp.write_text(json.dumps(body, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, out / SWEEP_FILE)
