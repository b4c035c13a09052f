"""The language-model boundary: one small abstract class, the errors a provider may raise, and
the registry of providers by name.

Providers: ``openai`` (any OpenAI-compatible server, over httpx), ``local`` (llama.cpp's server
for a GGUF file, spoken to through ``openai``) and ``replay`` (recorded answers, no network).
Each is registered under the prefix ``--model`` uses (``openai/<name>``) with its own frozen
options object; more can come from plugins (entry-point group ``saytap_eval.providers``).
Tests use a tiny fake behind the same interface.
"""

from __future__ import annotations

import abc
import hashlib
import json
import os
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, Mapping

from ..errors import ToolError


@dataclass(frozen=True)
class ChatRequest:
    """One sampling request. ``trial`` and ``seed`` make the five trials of a prompt distinct.

    ``metadata`` travels beside the messages (interface, command, trial) for providers that want
    to know what they are answering, such as test doubles; it is not sent to a model and is not
    part of the recording key.
    """

    model: str
    prompt: str
    temperature: float
    max_tokens: int
    seed: int
    trial: int
    metadata: Mapping[str, Any] = field(default_factory=dict, compare=False, hash=False)
    # the interface's JSON schema as an OpenAI ``response_format`` (``run --structured``); None = free text
    response_format: Mapping[str, Any] | None = field(default=None, hash=False)

    def canonical(self) -> dict:
        """The request's content without the model or trial: what a recording is keyed by.

        ``response_format`` is part of it only when set, so structured and free answers are keyed
        apart and the keys of free-text recordings stay what they were.
        """
        body = {"messages": [{"role": "user", "content": self.prompt}],
                "temperature": self.temperature, "max_tokens": self.max_tokens}
        if self.response_format is not None:
            body["response_format"] = self.response_format
        return body

    def key(self) -> str:
        """Recording key: hash of the canonical request plus the trial index."""
        blob = json.dumps(self.canonical(), sort_keys=True, ensure_ascii=False).encode()
        return f"{hashlib.sha256(blob).hexdigest()[:20]}-t{self.trial}"


@dataclass(frozen=True)
class Completion:
    """What a provider returned for one request."""

    text: str
    finish_reason: str | None = None
    usage: dict = field(default_factory=dict)
    latency_s: float = 0.0
    retries: int = 0
    model_id: str | None = None
    replayed: bool = False
    provenance: dict = field(default_factory=dict)
    # why the server's answer held no text (content that was not a string): a noanswer with this reason
    content_error: str | None = None


class ProviderError(Exception):
    """A request failed for this trial only (recorded as status=error; the run goes on)."""


class FatalProviderError(ToolError):
    """The run cannot go on (bad key, no quota, no recording): stop at once with this message."""


class Provider(abc.ABC):
    """A language model that answers ChatRequests."""

    name: str = "provider"

    @abc.abstractmethod
    def complete(self, request: ChatRequest) -> Completion:
        """Answer one request, or raise ProviderError / FatalProviderError."""

    def describe(self) -> dict:
        """Provenance of this provider (never secrets)."""
        return {"provider": self.name}

    def close(self) -> None:  # noqa: B027  (a no-op default: not every provider holds resources)
        """Release connections or processes."""

    def __enter__(self) -> Provider:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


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
                                     "for api.openai.com)")
    timeout: float = option(60.0, "--timeout", "seconds one HTTP request may take; each trial gets at most 180 s")

    def check(self) -> None:
        from .validate import check_openai_options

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


_REGISTRY: dict[str, ProviderSpec] = {}


def register(spec: ProviderSpec) -> ProviderSpec:
    if spec.name in _REGISTRY:
        raise ValueError(f"provider {spec.name!r} is registered twice")
    _REGISTRY[spec.name] = spec
    return spec


def _load_plugins() -> None:
    """Register providers from other packages (entry-point group ``saytap_eval.providers``).

    The entry point names a :class:`ProviderSpec` whose ``name`` equals the entry point's name.
    """
    from ..plugins import register_group

    def check(p) -> str | None:
        if not isinstance(p.obj, ProviderSpec):
            return f"names a {type(p.obj).__name__}, not a saytap_eval.harness.providers.ProviderSpec"
        if p.obj.name != p.name:
            return f"names the provider {p.obj.name!r}; the entry point must carry the same name"
        return None

    register_group("saytap_eval.providers", _REGISTRY, "provider", check)


def names() -> list[str]:
    """Registered provider names, built-ins first."""
    _load_plugins()
    return list(_REGISTRY)


def get_spec(name: str) -> ProviderSpec:
    _load_plugins()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown provider {name!r}; registered: {', '.join(_REGISTRY)}") from None


def option_flags() -> dict[str, tuple[str, str, Any]]:
    """Every provider option as ``flag -> (provider, field, default)``."""
    out = {}
    for spec in map(get_spec, names()):
        for f in fields(spec.options):
            out[f.metadata["flag"]] = (spec.name, f.name, f.default)
    return out


def _make_openai(model: str, opts: OpenAIOptions) -> Provider:
    from .openai_provider import OpenAIProvider
    from .validate import openai_key_env

    return OpenAIProvider(model, base_url=opts.base_url, api_key_env=openai_key_env(opts.base_url, opts.api_key_env),
                          timeout_s=float(opts.timeout))


def _make_local(model: str, opts: LocalOptions) -> Provider:
    from .local import LocalProvider

    return LocalProvider(opts.gguf, log_path=Path(opts.log_path), server=opts.server)


def _make_replay(name: str, opts: ReplayOptions) -> Provider:
    from .recordings import ReplayProvider

    return ReplayProvider(name or None)


register(ProviderSpec("openai", OpenAIOptions, _make_openai, describe=lambda m, o: f"{m} at {o.base_url}"))
register(ProviderSpec("local", LocalOptions, _make_local, describe=lambda m, o: f"{m} from {o.gguf}"))
register(ProviderSpec("replay", ReplayOptions, _make_replay, live=False, needs_name=False))
