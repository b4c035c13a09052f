"""The language-model boundary: one small abstract class, and the errors a provider may raise.

Providers: ``openai`` (any OpenAI-compatible server, over httpx), ``local`` (llama.cpp's server
for a GGUF file, spoken to through ``openai``) and ``replay`` (recorded answers, no network).
Tests use a tiny fake behind the same interface.
"""

from __future__ import annotations

import abc
import hashlib
import json
from dataclasses import dataclass, field


@dataclass(frozen=True)
class ChatRequest:
    """One sampling request. ``trial`` and ``seed`` make the five trials of a prompt distinct."""

    model: str
    prompt: str
    temperature: float
    max_tokens: int
    seed: int
    trial: int

    def canonical(self) -> dict:
        """The request's content without the model or trial: what a recording is keyed by."""
        return {"messages": [{"role": "user", "content": self.prompt}],
                "temperature": self.temperature, "max_tokens": self.max_tokens}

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


class ProviderError(Exception):
    """A request failed for this trial only (recorded as status=error; the run goes on)."""


class FatalProviderError(Exception):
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

    def close(self) -> None:
        """Release connections or processes."""

    def __enter__(self) -> "Provider":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
