"""Where a sweep's cells run: local processes (the default) or Ray. A cell is the unit of work.

``local``: one process per cell (``python -m saytap_eval.sweep.cell``), at most ``jobs`` at once.
A process that dies (killed, out of memory) loses only its own cell: the others go on, the cell is
reported ``lost``, and the next sweep resumes it from its run folder.

``ray``: one Ray task per cell (one CPU each) on a local Ray (``ray.init()``, ``jobs`` CPUs) or a
cluster (``ray.init(address=...)``); a Ray that is already initialized (a test's
``ray.init(num_cpus=2)``, a notebook) is used as it is. Tasks write the cell's folder under the
sweep folder, so on a cluster that folder must be on a file system every node sees. A worker that
dies fails its task alone (Ray's ``WorkerCrashedError``): the cell is ``lost`` as above.

Both give every cell the same code path (:func:`saytap_eval.sweep.cell.run_cell`), so both give
the same cells and the same numbers.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections import deque
from pathlib import Path
from typing import Callable

from saytap_eval.errors import EXIT_TOOL, UsageError, require
from saytap_eval.sweep.cell import log_path, result_path, run_cell

EXECUTORS = ("local", "ray")
WORKER_COMMAND = [sys.executable, "-m", "saytap_eval.sweep.cell"]
"""How the local executor starts one cell (tests put a wrapper here that kills its own worker)."""
POLL_S = 0.2
STOP_WAIT_S = 10.0

Report = Callable[[dict], None]


def _lost(name: str, why: str) -> dict:
    return {"name": name, "status": "lost", "resumed": False, "exit": EXIT_TOOL,
            "error": f"{why}; the next sweep resumes this cell from its run folder"}


def _exit_phrase(rc: int) -> str:
    if rc < 0:
        try:
            return f"was killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"was killed by signal {-rc}"
    return f"exited with status {rc} without a result"


def run_local(specs: list[dict], sweep: Path, jobs: int = 1, retries: int = 0, report: Report | None = None) -> list[dict]:
    """Run ``specs`` (cells of ``sweep/sweep.json``) in worker processes, ``jobs`` at once.

    Returns one result per cell, in the order they finished. Ctrl-C stops the workers (SIGTERM;
    their finished trials are kept) and is raised again.
    """
    if jobs < 1:
        raise UsageError("--jobs must be at least 1")
    report = report or (lambda r: None)
    pending = deque((spec, 0) for spec in specs)
    running: dict[str, tuple] = {}
    results: list[dict] = []
    try:
        while pending or running:
            while pending and len(running) < jobs:
                spec, tries = pending.popleft()
                name = spec["name"]
                result_path(sweep, name).unlink(missing_ok=True)
                log_path(sweep, name).parent.mkdir(parents=True, exist_ok=True)
                log = open(log_path(sweep, name), "a", encoding="utf-8")
                proc = subprocess.Popen([*WORKER_COMMAND, str(sweep), name], stdin=subprocess.DEVNULL, stdout=log,
                                        stderr=subprocess.STDOUT)
                running[name] = (proc, spec, tries, log)
            time.sleep(POLL_S)
            for name, (proc, spec, tries, log) in list(running.items()):
                rc = proc.poll()
                if rc is None:
                    continue
                log.close()
                del running[name]
                res = _read_result(result_path(sweep, name))
                if res is None:
                    if tries < retries:
                        pending.append((spec, tries + 1))
                        continue
                    res = _lost(name, f"its worker process (pid {proc.pid}) {_exit_phrase(rc)}")
                results.append(res)
                report(res)
    finally:
        _stop(running)
    return results


def _read_result(path: Path) -> dict | None:
    try:
        res = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return res if isinstance(res, dict) and "status" in res else None


def _stop(running: dict[str, tuple]) -> None:
    """Stop what is still running (Ctrl-C or an error in the driver): SIGTERM, then SIGKILL."""
    for proc, *_ in running.values():
        if proc.poll() is None:
            proc.terminate()
    deadline = time.monotonic() + STOP_WAIT_S
    for proc, _spec, _tries, log in running.values():
        try:
            proc.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()


def ray_cell(spec: dict, sweep: str, cwd: str | None = None) -> dict:
    """A Ray task's body: one cell, in the Ray worker's own process."""
    import socket

    if not Path(sweep).is_dir():
        return {"name": spec["name"], "status": "failed", "resumed": False, "exit": EXIT_TOOL,
                "error": f"the sweep folder {sweep} is not visible on node {socket.gethostname()}: on a cluster it "
                         "must be on a file system every node sees (docs/sweeps.md)"}
    if cwd and Path(cwd).is_dir():
        os.chdir(cwd)  # ./results/recordings (replay/<set>) as the driver sees it
    res = run_cell(spec, sweep)
    tmp = result_path(Path(sweep), spec["name"]).with_suffix(".json.tmp")
    tmp.write_text(json.dumps(res) + "\n", encoding="utf-8")
    os.replace(tmp, result_path(Path(sweep), spec["name"]))
    return res


def check_ray() -> None:
    """``--executor ray`` without Ray installed: one line naming the extra (exit 3), before any work."""
    require("ray", "ray", "saytap-eval sweep --executor ray")


def run_ray(specs: list[dict], sweep: Path, address: str | None = None, jobs: int | None = None, retries: int = 0,
            report: Report | None = None) -> list[dict]:
    """Run ``specs`` as Ray tasks (one CPU each); returns one result per cell as they finish."""
    check_ray()
    import ray

    report = report or (lambda r: None)
    owned = not ray.is_initialized()
    if owned:
        kwargs: dict = {"address": address} if address else {"num_cpus": jobs}
        ray.init(**kwargs, include_dashboard=False, log_to_driver=False, logging_level="ERROR")
    results: list[dict] = []
    refs: dict = {}
    try:
        task = ray.remote(num_cpus=1, max_retries=retries)(ray_cell)
        refs = {task.remote(spec, str(sweep), os.getcwd()): spec["name"] for spec in specs}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                name = refs.pop(ref)
                try:
                    res = ray.get(ref)
                except ray.exceptions.RayError as exc:  # the worker died, the node went away, the task failed
                    res = _lost(name, f"its Ray task failed ({type(exc).__name__}: {str(exc).splitlines()[0][:200]})")
                results.append(res)
                report(res)
    except BaseException:
        for ref in refs:
            ray.cancel(ref, force=True)
        raise
    finally:
        if owned:
            ray.shutdown()
    return results
