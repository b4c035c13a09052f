"""Render interface prompts with Jinja (StrictUndefined) and give each a stable version id."""

from __future__ import annotations

import hashlib
from functools import lru_cache

import jinja2

from .interfaces import get_interface
from .paths import prompts_dir


@lru_cache(maxsize=1)
def _env() -> jinja2.Environment:
    # StrictUndefined: a misspelt field fails loudly instead of rendering as an empty string.
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(prompts_dir())),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=False,
        autoescape=False,
    )


def render(interface: str, command: str) -> str:
    """The full prompt for one interface and command text.

    The template sees only ``command`` and the interface's declared fields.
    """
    iface = get_interface(interface)
    context = dict(iface.fields)
    context["command"] = command
    return _env().get_template(iface.prompt).render(**context).strip() + "\n"


def version(text: str) -> str:
    """A short, stable id of a rendered prompt (sha256 of its text)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]
