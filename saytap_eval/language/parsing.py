"""Shared pieces of the answer parsers: velocity and labelled rows in free model text.

A parser never raises on model text: it returns a ParseResult whose ``error`` says, for a
person, why no answer could be read. Models wrap answers in prose and code fences, so the
parsers look for the answer's lines rather than demanding the whole text be the answer.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from saytap_eval.language.constants import SAYTAP_FOOT_ORDER

_NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)"
# What may follow a velocity: the end, a space, closing markup, or sentence punctuation that ends
# the token. Anything else (``0,5``, ``0.5e3``, ``1/2``, ``1.0.5``, ``1,000``) is not a plain decimal.
_AFTER = r"(?=$|\s|[*`)\]]|[.,;!](?:$|\s)|m/s)"
_OUTPUT_RE = re.compile(rf"^\W*output\W*?:?\s*\**\s*({_NUM})", re.IGNORECASE)
_VELOCITY_RE = re.compile(rf"velocity[^\n\d+-]{{0,20}}({_NUM})", re.IGNORECASE)
_PLAIN_RE = re.compile(rf"({_NUM}){_AFTER}")
_TOKEN_RE = re.compile(r"[^\s*`]+")
_LABEL_RE = re.compile(r"^[\s>*`#|-]*([A-Za-z]{1,3})\s*[:=]\s*(.*?)\s*[`*|]*\s*$")


@dataclass(frozen=True)
class ParseResult:
    """What a parser read from one answer.

    Attributes:
        velocity: the velocity, or None when none was found.
        fields: interface-specific values (rows of bits, a gait name, sinusoid parameters).
        error: None when the answer parsed, else a readable reason.
    """

    velocity: float | None = None
    fields: dict[str, Any] = field(default_factory=dict)
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


def read_velocity(text: str) -> tuple[float | None, str | None]:
    """The velocity from an ``Output: <v>`` line, else from a ``velocity ... <v>`` phrase.

    Returns (velocity, None), (None, reason) when the number there is not a plain decimal
    (``0,5``, ``0.5e3``, ``1/2``, ``1.0.5``, ``1,000`` would otherwise read as 0, 0.5, 1 or 1.0),
    or (None, None) when there is no velocity at all.
    """
    found = None
    for line in text.splitlines():
        m = _OUTPUT_RE.match(line.strip())
        if m:
            found = (line.strip(), m)
            break
    if found is None:
        m = _VELOCITY_RE.search(text)
        if m is None:
            return None, None
        found = (text, m)
    where, m = found
    if _PLAIN_RE.match(where, m.start(1)) is None:
        token = _TOKEN_RE.match(where, m.start(1))
        shown = token.group(0)[:40] if token else m.group(1)
        return None, f"velocity {shown!r} is not a plain decimal number (expected e.g. 'Output: 0.5')"
    return float(m.group(1)), None


def find_velocity(text: str) -> float | None:
    """The velocity of an answer, or None when there is none or it is not a plain decimal."""
    return read_velocity(text)[0]


def labelled_block(text: str) -> tuple[dict[str, str], str | None]:
    """The first contiguous block of ``LABEL: value`` lines that names a foot.

    Returns the foot rows (label -> raw value) and an error when the block does not hold
    exactly one line for each of FL, FR, RL, RR.
    """
    blocks: list[list[tuple[str, str]]] = []
    current: list[tuple[str, str]] = []
    for raw in text.splitlines():
        m = _LABEL_RE.match(raw)
        if m and m.group(1).upper() != "OUTPUT" and m.group(2):
            current.append((m.group(1).upper(), m.group(2)))
            continue
        if current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    blocks = [b for b in blocks if any(label in SAYTAP_FOOT_ORDER for label, _ in b)]
    if not blocks:
        return {}, "no foot rows found (expected lines 'FL: ...', 'FR: ...', 'RL: ...', 'RR: ...')"
    block = blocks[0]
    labels = [label for label, _ in block]
    if len(block) != 4 or sorted(labels) != sorted(SAYTAP_FOOT_ORDER):
        return {}, f"expected exactly 4 rows FL, FR, RL, RR; found {len(block)} rows labelled {', '.join(labels)}"
    return dict(block), None


_NUMBER_RE = re.compile(rf"{_NUM}(?:[eE][-+]?\d+)?")


def read_numbers(foot: str, raw: str, names: str) -> tuple[list[float], str | None]:
    """The numbers of one labelled row (commas count as spaces): exactly one per word of ``names``.

    Returns the values and None, or ([], a reason naming the row and the expected form).
    """
    nums = _NUMBER_RE.findall(raw.replace(",", " "))
    if len(nums) != len(names.split()):
        return [], f"row {foot} needs {len(names.split())} numbers {names!r}; got {raw!r}"
    return [float(x) for x in nums], None


def parse_labelled(text: str, key: str, read_row, check=None) -> ParseResult:
    """The shape every row-per-foot format shares: four labelled rows, then the velocity.

    Args:
        text: the raw answer.
        key: the field name the four values are stored under.
        read_row: (foot, raw value) -> (value, error or None).
        check: optional list of values -> error or None (e.g. rows of unequal length).
    """
    if not text or not text.strip():
        return ParseResult(error="empty answer")
    rows, err = labelled_block(text)
    if err:
        return ParseResult(error=err)
    values = []
    for foot in SAYTAP_FOOT_ORDER:
        value, err = read_row(foot, rows[foot])
        if err:
            return ParseResult(error=err)
        values.append(value)
    err = check(values) if check else None
    if err:
        return ParseResult(error=err)
    return with_velocity(text, {key: values})


def with_velocity(text: str, fields: dict[str, Any]) -> ParseResult:
    """Attach the answer's velocity to parsed fields, or say that it is missing."""
    velocity, problem = read_velocity(text)
    if problem:
        return ParseResult(error=problem)
    if velocity is None:
        return ParseResult(error="no velocity found (expected a line 'Output: <velocity>')")
    return ParseResult(velocity=velocity, fields=fields)
