"""The Interface record and the registry of interfaces by name (built-ins, then plugins)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from saytap_eval.language.parsing import ParseResult
from saytap_eval.language.template import Template
from saytap_eval.registry import Registry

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


def _check(obj) -> str | None:
    if isinstance(obj, Interface):
        return None
    return f"names a {type(obj).__name__}, not a saytap_eval.language.interfaces.Interface"


REGISTRY: Registry[Interface] = Registry("interface", group="saytap_eval.interfaces",
                                        builtins=("saytap_eval.language.interfaces",), check=_check,
                                        name_of=lambda i: i.name)


def register(interface: Interface) -> Interface:
    """Register a built-in interface under its own name."""
    return REGISTRY.register(interface.name, interface)


def names() -> list[str]:
    """Registered interface names: the built-ins in their order, then plugins."""
    return REGISTRY.names()


def get_interface(name: str) -> Interface:
    """The interface registered as ``name``; an unknown name lists the registered ones."""
    return REGISTRY.get(name)
