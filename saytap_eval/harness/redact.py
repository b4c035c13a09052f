"""The one sanitizer for text from outside: secrets out, and only storable characters in.

A server may echo the request's headers anywhere in its response: an error body, the answer, the
``model`` or ``finish_reason`` field, ``usage``, its own headers (or a model may be asked to repeat
them). Everything that came back from the network, or from any provider, goes through
:func:`sanitize` (structured values: every string, dict keys included) or :func:`sanitize_answer`
(the answer text, where only the secret values are masked so a pattern that merely looks like a
header is not changed) before it reaches ``responses.jsonl``, a recording set, the report or the
terminal. Both also make the text storable (:func:`saytap_eval.errors.storable`: a lone surrogate,
valid in JSON, cannot be written as UTF-8 and would make the run impossible to resume).
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from typing import Any, Iterable, Mapping

from saytap_eval.errors import storable
from saytap_eval.harness.base import Completion

MASK = "[redacted]"
# Authorization: <scheme> <value>, "Authorization": "<value>", Bearer <value>, api-key / x-api-key headers
_PATTERNS = [
    re.compile(r"(?i)(authorization[\"']?\s*[:=]\s*[\"']?)(?:bearer\s+|basic\s+)?[^\s\"',;}]+"),
    re.compile(r"(?i)(bearer\s+)[^\s\"',;}]+"),
    re.compile(r"(?i)((?:x-)?api[-_]?key[\"']?\s*[:=]\s*[\"']?)[^\s\"',;}]+"),
]
# deeper than this a server's metadata is not metadata: it is cut, not walked (no recursion blow-up)
MAX_DEPTH = 32


def secrets_from_env(*names: str | None) -> list[str]:
    """The values of the named environment variables that are set (short values are ignored)."""
    return [v for n in names if n and (v := os.environ.get(n)) and len(v) >= 4]


def redact(text: str | None, secrets: Iterable[str] = ()) -> str | None:
    """``text`` with every secret value and every Authorization/Bearer/api-key value masked."""
    if not text:
        return text
    for s in secrets:
        text = text.replace(s, MASK)
    for pat in _PATTERNS:
        text = pat.sub(lambda m: m.group(1) + MASK, text)
    return text


def mask(text: str | None, secrets: Iterable[str] = ()) -> str | None:
    """``text`` with the secret values masked and nothing else changed (for model answers)."""
    for s in secrets:
        if text:
            text = text.replace(s, MASK)
    return text


def sanitize_answer(text: str | None, secrets: Iterable[str] = ()) -> str | None:
    """A model's answer: the secret values masked and lone surrogates replaced, nothing else changed."""
    return storable(mask(text, secrets)) if isinstance(text, str) else text


def sanitize(value: Any, secrets: Iterable[str] = (), _depth: int = 0) -> Any:
    """Any value from outside (a string, a number, a dict or list of them) with every string redacted and storable.

    Dict keys are strings too and are cleaned alike; tuples come back as lists (as JSON holds them);
    anything nested deeper than MAX_DEPTH, and any other type, becomes its (cleaned) ``repr`` cut short.
    """
    secrets = list(secrets)
    if isinstance(value, str):
        return storable(redact(value, secrets))
    if value is None or isinstance(value, (bool, int, float)):
        return value
    if _depth >= MAX_DEPTH:
        return "[nested too deep]"
    if isinstance(value, Mapping):
        return {sanitize(str(k), secrets): sanitize(v, secrets, _depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [sanitize(v, secrets, _depth + 1) for v in value]
    return storable(redact(repr(value)[:200], secrets))


def sanitize_completion(comp: Completion, secrets: Iterable[str] = ()) -> Completion:
    """Every field of a provider's answer cleaned (a plugin provider's as much as the built-in ones)."""
    secrets = list(secrets)
    return replace(comp, text=sanitize_answer(comp.text, secrets),
                   finish_reason=sanitize(comp.finish_reason, secrets) if isinstance(comp.finish_reason, str) else None,
                   usage=sanitize(comp.usage, secrets) if isinstance(comp.usage, Mapping) else {},
                   model_id=sanitize(comp.model_id, secrets) if isinstance(comp.model_id, str) else None,
                   provenance=sanitize(comp.provenance, secrets) if isinstance(comp.provenance, Mapping) else {},
                   content_error=sanitize(comp.content_error, secrets) if isinstance(comp.content_error, str) else None)
