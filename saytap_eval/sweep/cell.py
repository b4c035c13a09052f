"""One cell of a sweep, the unit of work: a fresh run, the cell's own resume, or nothing.

A cell's run folder is ``<sweep>/cells/<name>/``, its report ``<sweep>/reports/<name>/`` and its log
``<sweep>/logs/<name>.log``. Its state decides what a (re)run does:

- ``todo``: no folder (or an empty one): a new run;
- ``partial``: a run folder without ``summary.json`` (a worker was lost, a sweep was stopped): the
  run's own resume keeps the finished trials and does the rest, then the closed loop and summary;
- ``done``: ``summary.json`` is there: nothing is run (a missing report is written);
- a folder that holds another configuration's run, or something else, is refused (exit 2) before
  any work, so a grid that changed never mixes two experiments under one name.

``python -m saytap_eval.sweep.cell SWEEP_DIR CELL_NAME`` runs one cell of ``SWEEP_DIR/sweep.json``
(the local executor starts one such process per cell) and writes its result to
``logs/<name>.json``; a killed process leaves no result, and the next sweep resumes the cell.
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback
from pathlib import Path
from typing import Callable

from saytap_eval.errors import EXIT_BUG, EXIT_OK, EXIT_TOOL, EXIT_USAGE, ToolError, UsageError, printable
from saytap_eval.experiment.runner import OutputOptions, run_experiment
from saytap_eval.harness.run import identity_changes, run_identity
from saytap_eval.report import write_report
from saytap_eval.runs.folder import LOCK, SUMMARY, is_run_folder, read_config
from saytap_eval.sweep.grid import Cell

CELLS, REPORTS, LOGS = "cells", "reports", "logs"
SWEEP_FILE = "sweep.json"
TODO, PARTIAL, DONE = "todo", "partial", "done"


def cell_dir(sweep: Path, name: str) -> Path:
    return Path(sweep) / CELLS / name


def report_dir(sweep: Path, name: str) -> Path:
    return Path(sweep) / REPORTS / name


def log_path(sweep: Path, name: str) -> Path:
    return Path(sweep) / LOGS / f"{name}.log"


def result_path(sweep: Path, name: str) -> Path:
    return Path(sweep) / LOGS / f"{name}.json"


def cell_state(cell: Cell, folder: Path) -> str:
    """``todo``, ``partial`` or ``done``.

    Raises:
        UsageError: the folder holds something else, or a run of another configuration (the
            message names what changed).
    """
    folder = Path(folder)
    if not folder.exists():
        return TODO
    if not folder.is_dir():
        raise UsageError(f"cell {cell.name}: {folder} is a file, not a run folder")
    entries = [p.name for p in folder.iterdir() if p.name != LOCK]
    if not entries:
        return TODO
    if not is_run_folder(folder):
        raise UsageError(f"cell {cell.name}: {folder} is not a saytap-eval run folder (holds "
                         f"{', '.join(sorted(entries)[:3])}); remove it or sweep into another --out")
    old = read_config(folder)["identity"]
    changed = identity_changes(old, json.loads(json.dumps(run_identity(cell.config))))
    if changed:
        raise UsageError(f"cell {cell.name}: {folder} holds a run of another configuration ({'; '.join(changed)}); "
                         "remove that folder to redo the cell, or sweep into another --out")
    return DONE if (folder / SUMMARY).exists() else PARTIAL


def run_cell(spec: dict, sweep: str | Path, say: Callable[[str], None] | None = None) -> dict:
    """Run one cell (a :meth:`Cell.to_dict`) under ``sweep``; never raises for the cell's own errors.

    Returns:
        ``{"name", "status": "done" | "skipped" | "failed", "resumed", "error", "exit", "seconds"}``.
    """
    t0 = time.monotonic()
    cell = Cell.from_dict(spec)
    sweep = Path(sweep)
    log_path(sweep, cell.name).parent.mkdir(parents=True, exist_ok=True)
    result = {"name": cell.name, "status": "failed", "resumed": False, "error": None, "exit": EXIT_BUG}
    with open(log_path(sweep, cell.name), "a", encoding="utf-8") as log:
        def note(*parts) -> None:
            line = " ".join(str(p) for p in parts)
            log.write(line + "\n")
            log.flush()
            if say is not None:
                say(line)

        note(f"== cell {cell.name} (pid {os.getpid()}, {time.strftime('%Y-%m-%d %H:%M:%S')})")
        try:
            result.update(_run(cell, sweep, note))
            result["exit"] = EXIT_OK
        except UsageError as exc:
            result.update(error=str(exc), exit=EXIT_USAGE)
        except ToolError as exc:
            result.update(error=str(exc), exit=EXIT_TOOL)
        except Exception as exc:  # a bug in one cell must not stop the others; the traceback goes to its log
            log.write("".join(traceback.format_exception(exc)))
            result.update(error=f"internal error: {type(exc).__name__}: {exc} (traceback in "
                                f"{log_path(sweep, cell.name)})", exit=EXIT_BUG)
        if result["error"]:
            note(f"error: {printable(result['error'])}")
        result["seconds"] = round(time.monotonic() - t0, 2)
        note(f"== {result['status']} in {result['seconds']} s")
    return result


def _run(cell: Cell, sweep: Path, say: Callable[..., None]) -> dict:
    folder, report = cell_dir(sweep, cell.name), report_dir(sweep, cell.name)
    state = cell_state(cell, folder)
    if state == DONE:
        if cell.report and not (report / "index.html").exists():
            say(f"report: {write_report([folder], report)}")
        return {"status": "skipped"}
    if state == PARTIAL:
        say(f"resuming the half-finished run in {folder}")
    run_experiment(cell.config, options=cell.options(), say=say,
                   output=OutputOptions(out=folder, resume=state == PARTIAL, report=cell.report, report_out=report))
    return {"status": "done", "resumed": state == PARTIAL}


def read_sweep_cells(sweep: Path) -> dict[str, dict]:
    """The cells of ``sweep/sweep.json`` by name (what a worker process runs)."""
    path = Path(sweep) / SWEEP_FILE
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
        return {c["name"]: c for c in body["cells"]}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise UsageError(f"{path}: not a sweep file of saytap-eval ({type(exc).__name__}: {exc})") from None


def main(argv: list[str] | None = None) -> int:
    """``python -m saytap_eval.sweep.cell SWEEP_DIR CELL_NAME``: one cell, its result in ``logs/<name>.json``."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m saytap_eval.sweep.cell SWEEP_DIR CELL_NAME", file=sys.stderr)
        return EXIT_USAGE
    sweep, name = Path(argv[0]), argv[1]
    try:
        spec = read_sweep_cells(sweep)[name]
    except KeyError:
        print(f"no cell {name!r} in {sweep / SWEEP_FILE}", file=sys.stderr)
        return EXIT_USAGE
    except UsageError as exc:
        print(printable(exc), file=sys.stderr)
        return EXIT_USAGE
    result = run_cell(spec, sweep)
    tmp = result_path(sweep, name).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result) + "\n", encoding="utf-8")
    os.replace(tmp, result_path(sweep, name))
    return int(result["exit"])


if __name__ == "__main__":
    sys.exit(main())
