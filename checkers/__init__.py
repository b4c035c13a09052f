"""Domain-knowledge checkers, one per kind of command (paper App. E).

The paper implemented "a domain knowledge based check program for each command" and published
none; these are ours. A checker takes a Template and its command's params and returns a Verdict
with a reason a person can read. The rule each one applies is written in its docstring.
Other installed packages add checkers through the ``saytap_eval.checkers`` entry-point group
(saytap_eval/plugins.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

CORRECT, INCORRECT, NOANSWER = "correct", "incorrect", "noanswer"


@dataclass(frozen=True)
class Verdict:
    """A checker's judgement: ``correct``, ``incorrect`` or ``noanswer``, and why."""

    verdict: str
    reason: str

    @property
    def correct(self) -> bool:
        return self.verdict == CORRECT


def ok(reason: str) -> Verdict:
    return Verdict(CORRECT, reason)


def bad(reason: str) -> Verdict:
    return Verdict(INCORRECT, reason)


def noanswer(reason: str) -> Verdict:
    return Verdict(NOANSWER, reason)


Checker = Callable[..., Verdict]
_REGISTRY: dict[str, Checker] = {}


def checker(name: str) -> Callable[[Checker], Checker]:
    """Register a checker function under ``name``."""

    def deco(fn: Checker) -> Checker:
        if name in _REGISTRY:
            raise ValueError(f"checker {name!r} registered twice")
        _REGISTRY[name] = fn
        return fn

    return deco


def get_checker(name: str) -> Checker:
    """The checker registered as ``name`` (built-in, or from a ``saytap_eval.checkers`` plugin)."""
    _load_plugins()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown checker {name!r}; registered: {', '.join(sorted(_REGISTRY))}") from None


def names() -> list[str]:
    _load_plugins()
    return sorted(_REGISTRY)


def _load_plugins() -> None:
    from saytap_eval.plugins import load_checkers

    load_checkers()


def run_checker(name: str, template: Any, params: dict[str, Any] | None = None) -> Verdict:
    """Apply the named checker to a Template with the command's params."""
    return get_checker(name)(template, **(params or {}))


from . import gaits, stance, special, extended  # noqa: E402,F401,I001  (registration side effect, in registry order)
