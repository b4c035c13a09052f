"""Exit codes and the errors the command line maps to them (one small module, imported by all).

Exit status: 0 success (or a correct verdict), 1 an incorrect/unparseable answer or scores below
the baseline, 2 a usage or input error, 3 the tool itself failed (a provider error, a missing
recording, a missing optional dependency).
"""

from __future__ import annotations

import importlib.util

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
