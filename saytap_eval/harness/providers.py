"""Providers by name: each provider's frozen options, its rules, and the registry.

Providers: ``openai`` (any OpenAI-compatible server, over httpx), ``local`` (llama.cpp's server
for a GGUF file, spoken to through ``openai``) and ``replay`` (recorded answers, no network).
Each is registered under the prefix ``--model`` uses (``openai/<name>``) with its own frozen
options object; more can come from plugins (entry-point group ``saytap_eval.providers``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable

from saytap_eval.errors import UsageError, check_url, number
from saytap_eval.harness.base import ChatRequest, Completion, FatalProviderError, Provider, ProviderError
from saytap_eval.harness.local import LocalProvider
from saytap_eval.harness.openai_provider import OpenAIProvider
from saytap_eval.harness.recordings import ReplayProvider
from saytap_eval.registry import Registry

__all__ = ["ChatRequest", "Completion", "FatalProviderError", "Provider", "ProviderError", "ProviderSpec",
           "OpenAIOptions", "LocalOptions", "ReplayOptions", "REGISTRY", "register", "names", "get_spec"]

OPENAI_HOST = "api.openai.com"
DEFAULT_KEY_ENV = "OPENAI_API_KEY"
MAX_TIMEOUT_S = 600.0
"""s: beyond it ``--timeout`` is a typo, not an experiment."""
NO_KEY = "-"
"""``--api-key-env -``: send no key at all (what ``--resume`` uses unless the variable is named again)."""


def openai_key_env(base_url: str, api_key_env: str | None) -> str | None:
    """Which environment variable's key goes to ``base_url``.

    The named one when ``--api-key-env`` is given; otherwise ``$OPENAI_API_KEY``, but only for
    OpenAI's own host: a key for OpenAI must not be sent to an arbitrary endpoint. NO_KEY sends none.
    """
    if api_key_env == NO_KEY:
        return None
    if api_key_env:
        return api_key_env
    try:
        import httpx

        host = httpx.URL(str(base_url)).host
    except Exception:
        return None
    return DEFAULT_KEY_ENV if host == OPENAI_HOST else None


def check_openai_options(opts: Any) -> None:
    """The openai provider's options (raises ValueError, which the experiment reports as exit 2)."""
    try:
        check_url(opts.base_url)
        number(opts.timeout, "--timeout", 0, MAX_TIMEOUT_S, lo_open=True)
        if opts.api_key_env is not None and not str(opts.api_key_env).strip():
            raise UsageError("--api-key-env: give the name of an environment variable")
    except UsageError as exc:
        raise ValueError(str(exc)) from None


# --- the registry -------------------------------------------------------------------------------


def option(default: Any, flag: str, help: str) -> Any:
    """A provider option: a dataclass field whose metadata names its command-line flag."""
    return field(default=default, metadata={"flag": flag, "help": help})


@dataclass(frozen=True)
class OpenAIOptions:
    """Options of the ``openai`` provider (any OpenAI-compatible chat-completions server)."""

    base_url: str = option("https://api.openai.com/v1", "--base-url", "OpenAI-compatible endpoint (its /v1 root)")
    # None: $OPENAI_API_KEY, but only for OpenAI's own URL; another endpoint gets a key only when named
    api_key_env: str | None = option(None, "--api-key-env", "environment variable holding the API key; with "
                                     "--base-url a key is sent only when this names it (None: $OPENAI_API_KEY "
                                     "for api.openai.com; '-': no key; --resume sends one only when this is "
                                     "given again)")
    timeout: float = option(60.0, "--timeout", "seconds one HTTP request may take; each trial gets at most 180 s")

    def check(self) -> None:
        check_openai_options(self)


@dataclass(frozen=True)
class LocalOptions:
    """Options of the ``local`` provider (a GGUF file served by llama.cpp on 127.0.0.1)."""

    gguf: str | None = option(None, "--gguf", "GGUF file for --model local/<name>")
    log_path: str = option("llama_server.log", "--server-log", "where the llama.cpp server's output goes")
    server: str | None = option(None, "--llama-server", "llama.cpp's llama-server binary to serve the GGUF "
                                "(None: python -m llama_cpp.server); much faster with --structured")

    def check(self) -> None:
        if not self.gguf:
            raise ValueError("--model local/<name> needs --gguf FILE")
        if self.server is not None and not (os.path.isfile(self.server) and os.access(self.server, os.X_OK)):
            raise ValueError(f"--llama-server {self.server}: not an executable file")


@dataclass(frozen=True)
class ReplayOptions:
    """Options of the ``replay`` provider (none: the set is named in ``--model replay/<set>``)."""


@dataclass(frozen=True)
class ProviderSpec:
    """A provider kind, registered by name.

    Attributes:
        name: the prefix of ``--model`` (``openai``, ``local``, ``replay``).
        options: the frozen dataclass of its options; each field's metadata names its flag.
        make: ``(model name after the slash, options) -> Provider``; imports its module lazily.
        live: whether it calls a model (only live answers can be recorded).
        needs_name: whether ``--model`` must name a model after the slash.
        describe: a short phrase for the run's first line.
    """

    name: str
    options: type
    make: Callable[[str, Any], Provider]
    live: bool = True
    needs_name: bool = True
    describe: Callable[[str, Any], str] | None = None


def _check(obj) -> str | None:
    if isinstance(obj, ProviderSpec):
        return None
    return f"names a {type(obj).__name__}, not a saytap_eval.harness.providers.ProviderSpec"


REGISTRY: Registry[ProviderSpec] = Registry("provider", group="saytap_eval.providers",
                                            builtins=("saytap_eval.harness.providers",), check=_check,
                                            name_of=lambda s: s.name)


def register(spec: ProviderSpec) -> ProviderSpec:
    """Register a built-in provider under its own name."""
    return REGISTRY.register(spec.name, spec)


def names() -> list[str]:
    """Registered provider names, built-ins first."""
    return REGISTRY.names()


def get_spec(name: str) -> ProviderSpec:
    """The provider registered as ``name``; an unknown name lists the registered ones."""
    return REGISTRY.get(name)


def option_flags() -> dict[str, tuple[str, str, Any]]:
    """Every provider option as ``flag -> (provider, field, default)``."""
    out = {}
    for spec in map(get_spec, names()):
        for f in fields(spec.options):
            out[f.metadata["flag"]] = (spec.name, f.name, f.default)
    return out


def _make_openai(model: str, opts: OpenAIOptions) -> Provider:
    return OpenAIProvider(model, base_url=opts.base_url, api_key_env=openai_key_env(opts.base_url, opts.api_key_env),
                          timeout_s=float(opts.timeout))


def _make_local(model: str, opts: LocalOptions) -> Provider:
    return LocalProvider(opts.gguf, log_path=Path(opts.log_path), server=opts.server)


def _make_replay(name: str, opts: ReplayOptions) -> Provider:
    return ReplayProvider(name or None)


register(ProviderSpec("openai", OpenAIOptions, _make_openai, describe=lambda m, o: f"{m} at {o.base_url}"))
register(ProviderSpec("local", LocalOptions, _make_local, describe=lambda m, o: f"{m} from {o.gguf}"))
register(ProviderSpec("replay", ReplayOptions, _make_replay, live=False, needs_name=False))
