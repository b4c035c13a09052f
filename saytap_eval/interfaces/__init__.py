"""Interfaces between language and gait, registered by name.

An interface is one Jinja prompt in ``prompts/``, one parser (model text -> fields) and one
builder (fields -> Template), and optionally a JSON schema of its structured answer. The built-in
four register here in this order; other installed packages add theirs through the
``saytap_eval.interfaces`` entry-point group (saytap_eval/plugins.py), after the built-ins.
``get_interface`` lists the registered names in its error.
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
        name: registry key (``ours``, ``gait``, ``sinusoid``, ``phase``, or a plugin's).
        title: human label used in reports.
        prompt: file name of the Jinja template in ``prompts/``.
        parse: model text -> ParseResult.
        build: (ParseResult, seed) -> Template; the seed matters only for randomised builders.
        fields: values the prompt may use besides the command (examples, labels, sets).
        seeded: whether ``build`` uses its seed (Baseline 1 does).
        schema: JSON Schema of the structured answer (``run --structured`` sends it as
            ``response_format``); None when the interface has no JSON form.
        from_json: a schema-valid answer object -> the same answer in the free-text form, which
            ``parse`` then reads, so the two forms share every check.
        prompt_dir: folder holding ``prompt`` when it is not the toolkit's ``prompts/`` (plugins).
    """

    name: str
    title: str
    prompt: str
    parse: Parser
    build: Builder
    fields: dict[str, Any]
    seeded: bool = False
    schema: dict | None = None
    from_json: Callable[[dict], str] | None = None
    prompt_dir: str | None = None


_REGISTRY: dict[str, Interface] = {}


def register(interface: Interface) -> Interface:
    if interface.name in _REGISTRY:
        raise ValueError(f"interface {interface.name!r} is registered twice")
    _REGISTRY[interface.name] = interface
    return interface


def names() -> list[str]:
    """Registered interface names: the built-ins in their order, then plugins."""
    _load_plugins()
    return list(_REGISTRY)


def get_interface(name: str) -> Interface:
    _load_plugins()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown interface {name!r}; registered: {', '.join(_REGISTRY)}") from None


def _load_plugins() -> None:
    from ..plugins import load_interfaces

    load_interfaces()


from . import ours, gait, sinusoid, phase  # noqa: E402,F401,I001  (registration side effect, in registry order)
