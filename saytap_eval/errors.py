"""Exit codes and the errors the command line maps to them (one small module, imported by all).

Exit status: 0 success (or a correct verdict), 1 an incorrect/unparseable answer or scores below
the baseline, 2 a usage or input error, 3 the tool itself failed (a provider error, a missing
recording, a missing optional dependency, a full disk), 4 an unexpected error (a bug: one line
names it and the file its traceback went to), 130 Ctrl-C and 143 SIGTERM.

Text that came from outside (a server, a recording, a file) is made :func:`storable` before it is
written and :func:`printable` before it is shown, so no file holds invalid UTF-8 and no terminal
obeys an escape sequence.
"""

from __future__ import annotations

import errno
import importlib.util
import math
import re
from pathlib import Path
from typing import Any

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_TOOL, EXIT_BUG = 0, 1, 2, 3, 4
EXIT_SIGINT, EXIT_SIGTERM = 130, 143  # 128 + the signal's number, as a shell reports a killed job

# A lone surrogate (U+D800..U+DFFF) is the one thing a Python str can hold that UTF-8 cannot.
_SURROGATE = re.compile("[\ud800-\udfff]")
# C0 controls but tab and newline, DEL, and C1 controls (0x9b alone starts a CSI on some terminals)
_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f]")
# errors that mean the disk or the permissions stopped the tool, not a bug
STORAGE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EPERM, errno.EROFS, errno.EFBIG})


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


class ToolError(Exception):
    """The tool cannot go on (a provider refused, a recording or dependency is missing): exit status 3."""


class StorageError(ToolError):
    """The disk is full or a file cannot be written (exit 3); the message says what is kept."""


class MissingExtra(ToolError):
    """An optional dependency is not installed; the message names the extra that brings it."""


def require(module: str, extra: str, what: str) -> None:
    """Fail in one line, before any expensive work, when ``module`` is not importable.

    Args:
        module: the import name to look for (``rsl_rl``, ``llama_cpp``).
        extra: the package extra that installs it (``train``, ``local``).
        what: what needs it, for the message (``saytap-eval train``).
    """
    if importlib.util.find_spec(module) is None:
        raise MissingExtra(f"{what} needs the optional package {module!r}: pip install 'saytap-eval[{extra}]'")


# --- text from outside ----------------------------------------------------------------------------

def storable(text: str) -> str:
    """``text`` with every lone surrogate replaced by U+FFFD, so it can be written as UTF-8."""
    return _SURROGATE.sub("\ufffd", text) if isinstance(text, str) else text


def printable(text: Any) -> str:
    """``text`` safe for a terminal: control characters (ESC, BEL, CSI...) shown as ``\\xNN``, not obeyed.

    Newlines and tabs are kept: a message may have a second line.
    """
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}", storable(str(text)))


def is_storage_error(exc: BaseException) -> bool:
    """Whether ``exc`` is a full disk or a permission refusal (one line, exit 3), not a bug."""
    return isinstance(exc, OSError) and exc.errno in STORAGE_ERRNOS


def resume_hint(out: Path | str | None) -> str:
    """What to do after a run stopped early: the answers are kept and ``--resume`` continues."""
    if out is None or not (Path(out) / "responses.jsonl").exists():
        return "no answers were written yet"
    return f"finished trials are kept in {out}; continue with: saytap-eval run --resume {out}"


# --- value checks every part uses (each raises UsageError with one line naming the option) ---

def number(value: Any, flag: str, lo: float, hi: float, integer: bool = False, lo_open: bool = False) -> float | int:
    """``value`` as a finite number in [lo, hi] (or (lo, hi] with ``lo_open``), else a UsageError."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{flag} {value!r}: not a number") from None
    if not math.isfinite(x):
        raise UsageError(f"{flag} {value}: must be a finite number")
    if integer and x != int(x):
        raise UsageError(f"{flag} {value}: must be a whole number")
    if x < lo or (lo_open and x == lo) or x > hi:
        left = "(" if lo_open else "["
        show = (lambda v: str(int(v))) if integer else (lambda v: f"{v:g}")  # a seed's 2147483647, not 2.14748e+09
        raise UsageError(f"{flag} {value}: must be in {left}{show(lo)}, {show(hi)}]")
    return int(x) if integer else x


def check_url(url: str, flag: str = "--base-url") -> None:
    import httpx

    try:
        u = httpx.URL(str(url))
    except Exception as exc:  # httpx.InvalidURL and friends
        raise UsageError(f"{flag} {url!r}: not a valid URL ({exc})") from None
    if u.scheme not in ("http", "https") or not u.host:
        raise UsageError(f"{flag} {url!r}: expected an http(s) URL such as http://127.0.0.1:8000/v1")
