"""Remove secrets from text before it is stored or shown.

A server may echo the request's headers in an error body (or a model may be asked to repeat
them); anything that came back from the network goes through :func:`redact` before it reaches
``responses.jsonl``, the report or the terminal.
"""

from __future__ import annotations

import os
import re

MASK = "[redacted]"
# Authorization: <scheme> <value>, "Authorization": "<value>", Bearer <value>, api-key / x-api-key headers
_PATTERNS = [
    re.compile(r"(?i)(authorization[\"']?\s*[:=]\s*[\"']?)(?:bearer\s+|basic\s+)?[^\s\"',;}]+"),
    re.compile(r"(?i)(bearer\s+)[^\s\"',;}]+"),
    re.compile(r"(?i)((?:x-)?api[-_]?key[\"']?\s*[:=]\s*[\"']?)[^\s\"',;}]+"),
]


def secrets_from_env(*names: str | None) -> list[str]:
    """The values of the named environment variables that are set (short values are ignored)."""
    return [v for n in names if n and (v := os.environ.get(n)) and len(v) >= 4]


def redact(text: str | None, secrets: list[str] = ()) -> str | None:
    """``text`` with every secret value and every Authorization/Bearer/api-key value masked."""
    if not text:
        return text
    for s in secrets:
        text = text.replace(s, MASK)
    for pat in _PATTERNS:
        text = pat.sub(lambda m: m.group(1) + MASK, text)
    return text


def mask(text: str | None, secrets: list[str] = ()) -> str | None:
    """``text`` with the secret values masked and nothing else changed (for model answers)."""
    for s in secrets:
        if text:
            text = text.replace(s, MASK)
    return text
