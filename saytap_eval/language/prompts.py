"""Render interface prompts with Jinja (StrictUndefined) and give each a stable version id."""

from __future__ import annotations

import hashlib
from functools import lru_cache

import jinja2

from saytap_eval.language.interfaces import get_interface
from saytap_eval.paths import prompts_dir
from saytap_eval.registry import on_reset


@lru_cache(maxsize=8)
def _env(extra_dir: str | None = None) -> jinja2.Environment:
    # A plugin's own prompt folder is searched first, then the toolkit's, so a plugin prompt can
    # include the shared "_gait_definitions.j2".
    dirs = ([extra_dir] if extra_dir else []) + [str(prompts_dir())]
    # StrictUndefined: a misspelt field fails loudly instead of rendering as an empty string.
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(dirs),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=False,
        autoescape=False,
    )


on_reset(_env.cache_clear)  # a plugin's prompt folder goes with the plugin


def render(interface: str, command: str) -> str:
    """The full prompt for one interface and command text.

    The template sees only ``command`` and the interface's declared fields.
    """
    iface = get_interface(interface)
    context = dict(iface.fields)
    context["command"] = command
    return _env(iface.prompt_dir).get_template(iface.prompt).render(**context).strip() + "\n"


def version(text: str) -> str:
    """A short, stable id of a rendered prompt (sha256 of its text)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]
