"""Baseline 2: per-foot sinusoid parameters (a, b, c) (paper Sec. 4.1).

Foot i is on the ground at step t when sin(a_i * t + b_i) < c_i, t = 1..T. The prompt states
the strict '<' (the paper's text writes '<='; the reference sheet pins the prompt's form).
T is not in the prompt; T = 26, the length of every SayTap example, reproduces the paper's
example parameters approximately. It is configurable through ``SINUSOID_T``.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import SAYTAP_FOOT_ORDER, VELOCITIES
from saytap_eval.language.interfaces.base import Interface, register
from saytap_eval.language.parsing import ParseResult, parse_labelled, read_numbers
from saytap_eval.language.template import Template

SINUSOID_T = 26
EXAMPLES = [
    {"input": "Trot slowly", "velocity": 0.5, "params": {
        "FL": "0.13 10 -0.36", "FR": "0.13 8.7 -0.36", "RL": "0.13 8.7 -0.36", "RR": "0.13 10 -0.36"}},
    {"input": "Bound in place", "velocity": 0.0, "params": {
        "FL": "0.2 10 -0.36", "FR": "0.2 10 -0.36", "RL": "0.2 8.6 -0.36", "RR": "0.2 8.6 -0.36"}},
    {"input": "Pace backward fast", "velocity": -1.0, "params": {
        "FL": "0.5 8.9 0.58", "FR": "0.5 7 0.58", "RL": "0.5 8.9 0.58", "RR": "0.5 7 0.58"}},
]


def _read_row(foot: str, raw: str) -> tuple[list[float], str | None]:
    values, error = read_numbers(foot, raw, "a b c")
    if error:
        return values, error
    if not np.isfinite(values).all():
        return values, f"row {foot}: sinusoid parameters must be finite numbers"
    return values, None


def parse(text: str) -> ParseResult:
    """Read ``Output: <v>`` and four labelled lines of three numbers ``a b c``."""
    return parse_labelled(text, "params", _read_row)


def contacts(params: list[list[float]], T: int = SINUSOID_T) -> np.ndarray:
    """The 4 x T grid with 1 where sin(a t + b) < c, t = 1..T."""
    p = np.asarray(params, dtype=float)
    t = np.arange(1, T + 1)
    return (np.sin(p[:, :1] * t + p[:, 1:2]) < p[:, 2:3]).astype(np.uint8)


def build(result: ParseResult, seed: int = 0, T: int = SINUSOID_T) -> Template:
    """Evaluate the four sinusoids over one cycle of T steps; the seed is unused."""
    return Template(contacts(result.fields["params"], T), result.velocity)


_ABC = {"type": "object", "additionalProperties": False, "required": ["a", "b", "c"],
        "properties": {k: {"type": "number"} for k in "abc"}}
SCHEMA = {"type": "object", "additionalProperties": False, "required": ["velocity", *SAYTAP_FOOT_ORDER],
          "properties": {"velocity": {"type": "number", "enum": list(VELOCITIES)},
                         **{f: _ABC for f in SAYTAP_FOOT_ORDER}}}


def from_json(obj: dict) -> str:
    """The JSON form as the free-text form, so one parser checks both."""
    return f"Output: {obj['velocity']}\n" + "\n".join(f"{f}: {obj[f]['a']} {obj[f]['b']} {obj[f]['c']}"
                                                      for f in SAYTAP_FOOT_ORDER)


INTERFACE = register(Interface(
    name="sinusoid",
    title="Baseline 2 (sinusoid)",
    prompt="sinusoid.j2",
    parse=parse,
    build=build,
    fields={"velocities": list(VELOCITIES), "feet": list(SAYTAP_FOOT_ORDER), "examples": EXAMPLES},
    schema=SCHEMA,
    from_json=from_json,
))
