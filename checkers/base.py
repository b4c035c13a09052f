"""The Verdict record, its constructors and the registry of checkers by name (built-ins, then plugins)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from saytap_eval.registry import Registry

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
REGISTRY: Registry[Checker] = Registry(
    "checker", group="saytap_eval.checkers", builtins=("saytap_eval.language.checkers",),
    check=lambda fn: None if callable(fn) else f"names a {type(fn).__name__}, not a checker function")


def checker(name: str) -> Callable[[Checker], Checker]:
    """Register a checker function under ``name``."""

    def deco(fn: Checker) -> Checker:
        return REGISTRY.register(name, fn)

    return deco


def get_checker(name: str) -> Checker:
    """The checker registered as ``name`` (built-in, or from a ``saytap_eval.checkers`` plugin)."""
    return REGISTRY.get(name)


def names() -> list[str]:
    return sorted(REGISTRY.names())


def run_checker(name: str, template: Any, params: dict[str, Any] | None = None) -> Verdict:
    """Apply the named checker to a Template with the command's params."""
    return get_checker(name)(template, **(params or {}))
