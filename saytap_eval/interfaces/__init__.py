"""Interfaces between language and gait, registered by name.

An interface is one Jinja prompt in ``prompts/``, one parser (model text -> fields) and one
builder (fields -> Template). ``get_interface`` lists the registered names in its error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..parsing import ParseResult
from ..template import Template

Parser = Callable[[str], ParseResult]
Builder = Callable[..., Template]


@dataclass(frozen=True)
class Interface:
    """One language-to-gait interface.

    Attributes:
        name: registry key (``ours``, ``gait``, ``sinusoid``).
        title: human label used in reports.
        prompt: file name of the Jinja template in ``prompts/``.
        parse: model text -> ParseResult.
        build: (ParseResult, seed) -> Template; the seed matters only for randomised builders.
        fields: values the prompt may use besides the command (examples, labels, sets).
        seeded: whether ``build`` uses its seed (Baseline 1 does).
    """

    name: str
    title: str
    prompt: str
    parse: Parser
    build: Builder
    fields: dict[str, Any]
    seeded: bool = False


_REGISTRY: dict[str, Interface] = {}


def register(interface: Interface) -> Interface:
    if interface.name in _REGISTRY:
        raise ValueError(f"interface {interface.name!r} is registered twice")
    _REGISTRY[interface.name] = interface
    return interface


def names() -> list[str]:
    return list(_REGISTRY)


def get_interface(name: str) -> Interface:
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown interface {name!r}; registered: {', '.join(_REGISTRY)}") from None


from . import ours, gait, sinusoid  # noqa: E402,F401  (registration side effect)
