"""The language-model boundary: one small abstract class, its request and answer records, and the
errors a provider may raise. Tests use a tiny fake behind the same interface.
"""

from __future__ import annotations

import abc
import hashlib
import json
from dataclasses import dataclass, field
from typing import Any, Mapping

from saytap_eval.errors import ToolError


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
