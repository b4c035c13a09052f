"""Baseline 1: the model picks a velocity and one of five gait types (paper Sec. 4.1).

The random pattern generator then builds the template, so its seed must be derived from
(command, trial) for a replay to rebuild the very same template.
"""

from __future__ import annotations

import re

from saytap_eval.language.constants import GAITS, VELOCITIES
from saytap_eval.language.generator import generate_seeded
from saytap_eval.language.interfaces.base import Interface, register
from saytap_eval.language.parsing import ParseResult, with_velocity
from saytap_eval.language.template import Template

EXAMPLES = [
    {"input": "Trot slowly", "velocity": 0.5, "gait": "TROT"},
    {"input": "Bound in place", "velocity": 0.0, "gait": "BOUND"},
    {"input": "Pace backward fast", "velocity": -1.0, "gait": "PACE"},
]
# Longest names first so STAND_3LEGS is not read as STAND.
_GAIT_RE = re.compile(r"\b(" + "|".join(sorted(GAITS, key=len, reverse=True)) + r")\b", re.IGNORECASE)


def parse(text: str) -> ParseResult:
    """Read ``Output: <v>`` and the first gait name (a ``Gait:`` line is preferred)."""
    if not text or not text.strip():
        return ParseResult(error="empty answer")
    gait_lines = [ln for ln in text.splitlines() if ln.strip().lower().startswith("gait")]
    m = None
    for candidate in gait_lines + [text]:
        m = _GAIT_RE.search(candidate)
        if m:
            break
    if not m:
        return ParseResult(error=f"no gait type found (expected one of {', '.join(GAITS)})")
    return with_velocity(text, {"gait": m.group(1).upper()})


def build(result: ParseResult, seed: int = 0) -> Template:
    """Run the random pattern generator for the chosen gait with the given seed."""
    return generate_seeded(result.fields["gait"], seed, result.velocity)


SCHEMA = {"type": "object", "additionalProperties": False, "required": ["velocity", "gait"],
          "properties": {"velocity": {"type": "number", "enum": list(VELOCITIES)},
                         "gait": {"type": "string", "enum": list(GAITS)}}}


def from_json(obj: dict) -> str:
    """The JSON form as the free-text form, so one parser checks both."""
    return f"Output: {obj['velocity']}\nGait: {obj['gait']}"


INTERFACE = register(Interface(
    name="gait",
    title="Baseline 1 (gait type)",
    prompt="gait.j2",
    parse=parse,
    build=build,
    fields={"velocities": list(VELOCITIES), "gaits": list(GAITS), "examples": EXAMPLES},
    seeded=True,
    schema=SCHEMA,
    from_json=from_json,
))
