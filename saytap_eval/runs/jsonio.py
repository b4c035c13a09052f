"""Total JSON readers: every file the tool reads is either a value of the expected shape or one error
naming the file and line.

A file may come from anywhere (a colleague's run folder, a downloaded recording set, a disk that
filled up mid-write). Bad UTF-8, a JSON syntax error, nesting deeper than MAX_DEPTH (which would
exhaust Python's recursion on the way in or later), a value of the wrong type and a file larger
than its cap all become the caller's error class: :class:`~saytap_eval.errors.UsageError` (exit 2)
for the user's input, :class:`~saytap_eval.errors.ToolError` (exit 3) for the tool's own data.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterator

# No file the tool writes nests deeper than about 8 (a summary's per-command closed-loop table).
MAX_DEPTH = 64
# A run's summary or config is kilobytes; responses.jsonl of 30 commands x 5 trials x 4 interfaces
# with capped answers is tens of megabytes.
MAX_FILE_BYTES = 512 * 1024 * 1024
# One trial record: a 64 Ki-character answer escaped (6 bytes a character at worst) plus its rollout.
MAX_LINE_BYTES = 8 * 1024 * 1024


def too_deep(obj: Any, limit: int = MAX_DEPTH) -> bool:
    """Whether ``obj`` nests lists and dicts deeper than ``limit`` (iterative: no recursion itself)."""
    stack = [(obj, 1)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, (dict, list)):
            if depth > limit:
                return True
            stack.extend((v, depth + 1) for v in (value.values() if isinstance(value, dict) else value))
    return False


def parse(text: str, where: str, error: type[Exception], kind: str = "valid JSON") -> Any:
    """``text`` as JSON, or ``error`` naming ``where`` (a file, or ``file:line`` for one line)."""
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"{_at(where, exc.lineno)}: not {kind} ({exc.msg} at column {exc.colno})") from None
    except RecursionError:
        raise error(f"{_at(where, 1)}: nested too deeply to be read (more than {MAX_DEPTH} levels)") from None
    if too_deep(obj):
        raise error(f"{_at(where, 1)}: nested too deeply to be read (more than {MAX_DEPTH} levels)")
    return obj


def _at(where: str, lineno: int) -> str:
    # a where that already names its line (file:12) keeps it; a file gets the line of the problem
    return where if where.rsplit(":", 1)[-1].isdigit() else f"{where}:{lineno}"


def decode(data: bytes, where: str, error: type[Exception], first_line: int = 1) -> str:
    """``data`` as strict UTF-8, or ``error`` naming the line of the first bad byte."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = first_line + data.count(b"\n", 0, exc.start)
        raise error(f"{where}:{line}: not valid UTF-8 (byte {data[exc.start]:#04x} at offset {exc.start})") from None


def read_bytes(path: Path, what: str, error: type[Exception], max_bytes: int | None = None) -> bytes:
    """The file's bytes, after its size is checked (a 10 GB file is not read to find out)."""
    path = Path(path)
    max_bytes = MAX_FILE_BYTES if max_bytes is None else max_bytes
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise error(f"{path}: {size} bytes is too large for {what} (at most {max_bytes})")
        return path.read_bytes()
    except FileNotFoundError:
        raise error(f"{path} not found: {what}") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder, not {what}") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None


def read_json(path: Path, what: str, error: type[Exception], expect: type = dict,
              max_bytes: int | None = None) -> Any:
    """A whole JSON file of type ``expect`` (dict by default); ``what`` says what it should be."""
    path = Path(path)
    obj = parse(decode(read_bytes(path, what, error, max_bytes), str(path), error), str(path), error)
    if not isinstance(obj, expect):
        raise error(f"{path}:1: expected a JSON {_kind(expect)} ({what}), found {_kind(type(obj))}")
    return obj


def iter_lines(data: bytes, path: Path, error: type[Exception],
               max_line: int | None = None) -> Iterator[tuple[int, str]]:
    """``(line number, text)`` of each non-blank line of a JSON-lines file's bytes, each strict UTF-8."""
    max_line = MAX_LINE_BYTES if max_line is None else max_line
    start, lineno = 0, 0
    while start < len(data):
        end = data.find(b"\n", start)
        end = len(data) if end < 0 else end
        lineno += 1
        raw = data[start:end]
        start = end + 1
        if len(raw) > max_line:
            raise error(f"{path}:{lineno}: a line of {len(raw)} bytes is too long (at most {max_line})")
        if raw.strip():
            yield lineno, decode(raw, str(path), error, first_line=lineno)


def _kind(t: type) -> str:
    return {dict: "object", list: "array", str: "string", int: "number", float: "number", bool: "boolean",
            type(None): "null"}.get(t, t.__name__)
