"""The run folder: the one module that writes and reads it.

A run folder holds ``config.json`` (what was run), ``responses.jsonl`` (one TrialRecord per line,
appended and flushed as each trial finishes), ``summary.json``, ``scores.csv``/``per_command.csv``
(flat views for spreadsheets) and ``sim_series.npz`` (closed-loop time series). Everything that
reads a run (``--resume``, the report, :func:`saytap_eval.load_run`) goes through here, so a torn
or hand-edited file is caught in one place: a half-written last line (a kill mid-write) is set
aside into ``responses.torn.jsonl`` with a warning and its trial is done again; any other line
that is not a trial record, and a malformed ``config.json``/``summary.json``, is a
:class:`RunFolderError` naming the file and line.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Callable, Iterable

from saytap_eval.runs.jsonio import iter_lines, parse, read_bytes, read_json
from saytap_eval.runs.records import (
    RAW_TEXT_CAP,
    REASON_CAP,
    SCHEMA_VERSION,
    TOOL,
    RunFolderError,
    TrialRecord,
    cap_reason,
    cap_text,
    clean,
    dumps_line,
    jsonable,
    latest,
)

RESPONSES = "responses.jsonl"
TORN = "responses.torn.jsonl"
CONFIG = "config.json"
SUMMARY = "summary.json"
SCORES = "scores.csv"
PER_COMMAND = "per_command.csv"
SERIES = "sim_series.npz"
LOCK = ".lock"
CLIPS = "clips"  # rendered clips of the closed loop (issue 24): clips/<name>.mp4 and clips/clips.json
CLIPS_INDEX = "clips.json"
class TrialLog:
    """Appends TrialRecords to ``responses.jsonl``, each line written whole and flushed at once."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / RESPONSES
        self._fh = open(self.path, "a", encoding="utf-8")

    def write(self, record: TrialRecord) -> None:
        self._fh.write(dumps_line(record))
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> TrialLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_trials(folder: Path, repair: bool = False, warn: Callable[[str], None] | None = None) -> list[TrialRecord]:
    """Every trial record of a run folder, in file order.

    A last line without its newline was torn by a kill mid-write: it is skipped with a warning,
    and with ``repair`` (``--resume``) moved to ``responses.torn.jsonl`` so the next record starts
    on a line of its own. Any other bad line raises RunFolderError naming file and line.
    """
    path = Path(folder) / RESPONSES
    if not path.exists():
        return []
    data = read_bytes(path, "a run's trial records", RunFolderError)
    complete_end = data.rfind(b"\n") + 1
    body, tail = data[:complete_end], data[complete_end:]
    out = []
    for lineno, raw in iter_lines(body, path, RunFolderError):
        where = f"{path}:{lineno}"
        try:
            obj = parse(raw, where, RunFolderError, kind="a JSON line")
        except RunFolderError as exc:
            raise RunFolderError(f"{exc}; fix or delete that line, then resume") from None
        out.append(TrialRecord.from_dict(obj, where))
    if tail.strip():
        lineno = body.count(b"\n") + 1
        msg = f"{path}:{lineno}: the last line is incomplete (a run was killed mid-write)"
        if repair:
            with open(Path(folder) / TORN, "ab") as fh:
                fh.write(tail + b"\n")
            with open(path, "r+b") as fh:
                fh.truncate(complete_end)
            msg += f"; set aside in {TORN}, its trial will be done again"
        else:
            msg += "; ignored"
        (warn or (lambda m: None))(msg)
    elif tail and repair:
        with open(path, "r+b") as fh:
            fh.truncate(complete_end)
    return out


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def write_trials(folder: Path, records: Iterable[TrialRecord | dict]) -> None:
    """Replace responses.jsonl with one line per trial (after the closed loop added ``sim``).

    Written to a temporary file and renamed, so a kill leaves either the old file or the new one.
    """
    recs = [r if isinstance(r, TrialRecord) else TrialRecord.from_dict(r) for r in records]
    _atomic_write(Path(folder) / RESPONSES, "".join(dumps_line(r) for r in recs))


def _read_json_object(path: Path, what: str) -> dict:
    return read_json(path, what, RunFolderError)


def write_config(folder: Path, meta: dict) -> None:
    """config.json: the run's identity (what ``--resume`` checks) and provenance."""
    body = dict(tool=TOOL, schema_version=SCHEMA_VERSION, **meta)
    _atomic_write(Path(folder) / CONFIG, json.dumps(clean(body), indent=2, default=jsonable) + "\n")


def read_config(folder: Path) -> dict:
    path = Path(folder) / CONFIG
    cfg = _read_json_object(path, "not a run folder of saytap-eval")
    if not isinstance(cfg.get("identity"), dict):
        raise RunFolderError(f"{path}:1: no 'identity' object: not a config.json written by saytap-eval")
    if not isinstance(cfg.get("schema_version", 0), int) or cfg.get("schema_version", 0) > SCHEMA_VERSION:
        raise RunFolderError(f"{path}: schema_version {cfg['schema_version']} is newer than this toolkit's")
    return cfg


def write_summary(folder: Path, summary: dict) -> None:
    body = dict(summary, schema_version=SCHEMA_VERSION)
    _atomic_write(Path(folder) / SUMMARY, json.dumps(clean(body), indent=2, default=jsonable) + "\n")


def read_summary(folder: Path) -> dict:
    path = Path(folder) / SUMMARY
    summary = _read_json_object(path, "not a finished run folder (no summary.json)")
    if not isinstance(summary.get("interfaces"), dict):
        raise RunFolderError(f"{path}:1: no 'interfaces' object: not a summary.json written by saytap-eval")
    return summary


def write_tables(folder: Path, scores: Any, per_command: Any) -> None:
    """The flat views for spreadsheets: ``scores.csv`` (one row per trial) and ``per_command.csv``."""
    scores.to_csv(Path(folder) / SCORES, index=False)
    per_command.to_csv(Path(folder) / PER_COMMAND, index=False)


def write_series(folder: Path, keys: list[str], vx: Any, desired: Any, realized: Any) -> None:
    """The closed loop's time series per trial key (forward velocity, desired and realized contacts)."""
    import numpy as np

    np.savez_compressed(Path(folder) / SERIES, keys=np.array(keys), vx=vx, desired=desired, realized=realized)


def read_series(folder: Path) -> dict[str, tuple]:
    """``trial key -> (vx, desired, realized)`` from ``sim_series.npz``; empty when the run has none."""
    import numpy as np

    path = Path(folder) / SERIES
    if not path.exists():
        return {}
    try:
        with np.load(path, allow_pickle=False) as z:
            return {str(k): (z["vx"][j], z["desired"][j], z["realized"][j]) for j, k in enumerate(z["keys"])}
    except (OSError, ValueError, KeyError) as exc:
        raise RunFolderError(f"{path}: not a readable closed-loop series file ({type(exc).__name__}: {exc})") from None


def _clip_name(name: str) -> str:
    if not name or "/" in name or "\\" in name or name.startswith(".") or not name.isascii():
        raise RunFolderError(f"{name!r}: not a clip file name")
    return name


def clip_path(folder: Path, name: str) -> Path:
    """Where the clip ``name`` is written (``clips/<name>``; the folder is made)."""
    d = Path(folder) / CLIPS
    d.mkdir(exist_ok=True)
    return d / _clip_name(name)


def write_clips_index(folder: Path, index: dict) -> None:
    """``clips/clips.json``: how the clips were made (status, GL backend, note) and one entry per clip."""
    d = Path(folder) / CLIPS
    d.mkdir(exist_ok=True)
    _atomic_write(d / CLIPS_INDEX, json.dumps(clean(index), indent=2, default=jsonable) + "\n")


def read_clips(folder: Path) -> dict:
    """The clips index with each entry's ``file`` checked to be a clip of this folder (``path`` added);
    ``{}`` when the run has no clips. Entries whose file is missing are dropped."""
    path = Path(folder) / CLIPS / CLIPS_INDEX
    if not path.exists():
        return {}
    index = _read_json_object(path, "not a clips index of saytap-eval")
    clips = []
    for entry in index.get("clips") or []:
        if not isinstance(entry, dict) or not isinstance(entry.get("file"), str):
            raise RunFolderError(f"{path}: a clip entry without its file name")
        f = Path(folder) / CLIPS / _clip_name(entry["file"])
        if f.is_file():
            clips.append(dict(entry, path=f))
    return dict(index, clips=clips)


def is_run_folder(folder: Path) -> bool:
    """Whether ``folder`` holds a run of this tool (its config.json has the identity)."""
    try:
        read_config(folder)
    except RunFolderError:
        return False
    return True


def check_out_folder(path: Path, resume: bool) -> None:
    """Refuse, before any request, a folder that must not be written (nothing is touched).

    New runs need a missing or empty folder (a stale ``.lock`` alone counts as empty) whose
    nearest existing parent is writable; ``--resume`` needs an existing run folder.
    """
    path = Path(path)
    if resume:
        if not path.exists():
            raise RunFolderError(f"--resume {path}: no such folder")
        if not path.is_dir():
            raise RunFolderError(f"--resume {path}: not a folder")
        read_config(path)  # names the file when it is missing or broken
        if not os.access(path, os.W_OK | os.X_OK):
            raise RunFolderError(f"--resume {path}: the folder is not writable")
        return
    if path.is_symlink() and not path.exists():
        raise RunFolderError(f"--out {path}: a dangling symlink (to {os.readlink(path)}); remove it or give another --out")
    if path.exists():
        if not path.is_dir():
            raise RunFolderError(f"--out {path}: is a file, not a folder")
        entries = [p.name for p in path.iterdir() if p.name != LOCK]
        if entries:
            if is_run_folder(path):
                raise RunFolderError(f"{path} already holds a run; use --resume {path} or another --out")
            raise RunFolderError(f"--out {path}: the folder is not empty and is not a saytap-eval run "
                                 f"(holds {', '.join(sorted(entries)[:3])}{', ...' if len(entries) > 3 else ''}); "
                                 "refusing to write into it")
        if not os.access(path, os.W_OK | os.X_OK):
            raise RunFolderError(f"--out {path}: the folder is not writable")
        return
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise RunFolderError(f"--out {path}: cannot create it ({parent} is not a writable folder)")


class RunLock:
    """An exclusive lock on a run folder (``.lock``, flock) so a run and a resume never both write it.

    The kernel drops the lock when the process dies, so a killed run never leaves a stale lock.
    Re-entrant within one process (the CLI holds it around the whole run, the sampler again).
    """

    _held: dict[str, list] = {}

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self._key = str(self.folder.resolve())

    def __enter__(self) -> RunLock:
        held = RunLock._held.get(self._key)
        if held is not None:
            held[1] += 1
            return self
        self.folder.mkdir(parents=True, exist_ok=True)
        fh = open(self.folder / LOCK, "a+")
        try:
            import fcntl

            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # no flock on this platform: run unlocked
            pass
        except OSError:
            fh.seek(0)
            owner = fh.read().strip() or "unknown"
            fh.close()
            raise RunFolderError(f"{self.folder} is being written by another saytap-eval process (pid {owner}); "
                                 "wait for it to finish or stop it first") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        RunLock._held[self._key] = [fh, 1]
        return self

    def __exit__(self, *exc) -> None:
        held = RunLock._held[self._key]
        held[1] -= 1
        if held[1] == 0:
            del RunLock._held[self._key]
            held[0].close()


__all__ = ["SCHEMA_VERSION", "TrialRecord", "TrialLog", "RunFolderError", "RunLock", "read_trials",
           "latest", "write_trials", "write_config", "read_config", "write_summary", "read_summary",
           "is_run_folder", "check_out_folder", "cap_text", "cap_reason", "RAW_TEXT_CAP", "REASON_CAP", "dumps_line",
           "write_tables", "write_series", "read_series", "clip_path", "write_clips_index", "read_clips", "CLIPS",
           "CLIPS_INDEX", "RESPONSES", "CONFIG", "SUMMARY", "SCORES", "PER_COMMAND",
           "SERIES"]
