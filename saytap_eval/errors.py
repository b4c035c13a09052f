"""Exit codes and the errors the command line maps to them (one small module, imported by all).

Exit status: 0 success (or a correct verdict), 1 an incorrect/unparseable answer or scores below
the baseline, 2 a usage or input error, 3 the tool itself failed (a provider error, a missing
recording, a missing optional dependency).
"""

from __future__ import annotations

import importlib.util
import math
from typing import Any

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_TOOL = 0, 1, 2, 3


class UsageError(Exception):
    """Bad input from the user: reported in one line, exit status 2."""


class ToolError(Exception):
    """The tool cannot go on (a provider refused, a recording or dependency is missing): exit status 3."""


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
        raise UsageError(f"{flag} {value}: must be in {left}{lo:g}, {hi:g}]")
    return int(x) if integer else x


def check_url(url: str, flag: str = "--base-url") -> None:
    import httpx

    try:
        u = httpx.URL(str(url))
    except Exception as exc:  # httpx.InvalidURL and friends
        raise UsageError(f"{flag} {url!r}: not a valid URL ({exc})") from None
    if u.scheme not in ("http", "https") or not u.host:
        raise UsageError(f"{flag} {url!r}: expected an http(s) URL such as http://127.0.0.1:8000/v1")
