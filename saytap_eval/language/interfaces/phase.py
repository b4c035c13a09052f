"""A fourth interface: per-foot gait parameters in the units people use (issue 12).

The model gives the velocity and, per foot, a stepping frequency in Hz, a phase offset in [0, 1)
and a duty factor (the share of the cycle on the ground), the quantities of walk-these-ways'
gait parameters and MuJoCo Playground's phase-offset gait tables (reference sheet
``robustness-and-gait-parameters.md``, section 2). Baseline 2 (paper Sec. 4.1) has the same
freedom in the unnatural parametrization sin(a t + b) < c; this one tells whether the parameters
or the mathematics hurt.

Compilation into a 4 x T template at 50 Hz (paper Sec. 3: one column per control step):
- T is the shortest cycle, at most ``MAX_T`` = 200 steps, that holds a whole number of cycles
  n_i of every stepping foot, each ending within half a step of the foot's own period
  (|T - n_i * 50 / f_i| <= 0.5); the foot then steps at exactly n_i cycles per T. A foot whose
  duty is 0 or 1 (or whose frequency is 0) holds one state and does not constrain T. When no
  foot steps, T = ``DEFAULT_T`` = 26, the length of every SayTap example.
- Foot i is on the ground at step t = 0..T-1 when ((n_i t / T - offset_i) mod 1) < duty_i: the
  offset is where in the cycle the foot touches down, and it stays down for duty_i of the cycle.
  With this sign the reference sheet's offset tables read as stated (trot 0, 0.5, 0.5, 0; the
  lateral-sequence walk 0, 0.5, 0.75, 0.25 puts RL, FL, RR, FR in that order); walk-these-ways
  writes foot phase = clock + offset, the mirror image, identical for trot, pace, bound and pronk.
"""

from __future__ import annotations

import math

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ, MAX_T, SAYTAP_FOOT_ORDER, VELOCITIES
from saytap_eval.language.interfaces.base import Interface, register
from saytap_eval.language.parsing import ParseResult, parse_labelled, read_numbers
from saytap_eval.language.template import Template, TemplateError

DEFAULT_T = 26
MAX_HZ = CONTROL_HZ / 2  # a cycle shorter than two control steps cannot hold a swing and a stance

# The prompt's three examples in these units (reference sheet section 2 templates, T = 26):
# 1.92 Hz = 50 Hz / 26 steps; duty = ones / 26; offset = first step on the ground / 26 (pace: period 13 steps, 3.85 Hz).
EXAMPLES = [
    {"input": "Trot slowly", "velocity": 0.5, "params": {
        "FL": "1.92 0 0.65", "FR": "1.92 0.34 0.65", "RL": "1.92 0.34 0.65", "RR": "1.92 0 0.65"}},
    {"input": "Bound in place", "velocity": 0.0, "params": {
        "FL": "1.92 0 0.46", "FR": "1.92 0 0.46", "RL": "1.92 0.23 0.46", "RR": "1.92 0.23 0.46"}},
    {"input": "Pace backward fast", "velocity": -1.0, "params": {
        "FL": "3.85 0 0.69", "FR": "3.85 0.3 0.69", "RL": "3.85 0 0.69", "RR": "3.85 0.3 0.69"}},
]


def check_params(foot: str, freq: float, offset: float, duty: float) -> str | None:
    """None when one foot's (frequency, offset, duty) are in range, else why not."""
    if not all(math.isfinite(x) for x in (freq, offset, duty)):
        return f"row {foot}: frequency, offset and duty must be finite numbers"
    if not 0 <= freq <= MAX_HZ:
        return f"row {foot}: frequency {freq:g} Hz is outside [0, {MAX_HZ:g}] Hz"
    if not 0 <= offset < 1:
        return f"row {foot}: phase offset {offset:g} is outside [0, 1)"
    if not 0 <= duty <= 1:
        return f"row {foot}: duty factor {duty:g} is outside [0, 1]"
    return None


def _read_row(foot: str, raw: str) -> tuple[list[float], str | None]:
    values, error = read_numbers(foot, raw, "frequency offset duty")
    return values, error or check_params(foot, *values)


def parse(text: str) -> ParseResult:
    """Read ``Output: <v>`` and four labelled lines ``frequency offset duty``."""
    return parse_labelled(text, "params", _read_row)


def _steps(freq: float, duty: float) -> bool:
    return freq > 0 and 0 < duty < 1


def cycle_length(freqs: list[float], duties: list[float]) -> int:
    """T: the shortest common cycle of the stepping feet (module docstring); raises TemplateError."""
    periods = [CONTROL_HZ / f for f, d in zip(freqs, duties) if _steps(f, d)]
    if not periods:
        return DEFAULT_T
    for T in range(1, MAX_T + 1):
        if all(round(T / p) >= 1 and abs(T - round(T / p) * p) <= 0.5 for p in periods):
            return T
    hz = ", ".join(dict.fromkeys(f"{f:g}" for f, d in zip(freqs, duties) if _steps(f, d)))
    raise TemplateError(f"the frequencies {hz} Hz share no cycle of at most {MAX_T} steps ({MAX_T / CONTROL_HZ:g} s)")


def contacts(params: list[list[float]]) -> np.ndarray:
    """The 4 x T contact grid of four (frequency Hz, offset, duty) triples."""
    freqs, offsets, duties = (list(col) for col in zip(*params))
    T = cycle_length(freqs, duties)
    t = np.arange(T)
    rows = []
    for f, off, d in zip(freqs, offsets, duties):
        n = round(T * f / CONTROL_HZ) if _steps(f, d) else 0
        # rounded so that float noise (6/26 - 0.23 = -1e-17) does not move a boundary by a step
        phase = np.round((n * t / T - off) % 1.0, 9) % 1.0
        rows.append(phase < d)
    return np.array(rows, dtype=np.uint8)


def build(result: ParseResult, seed: int = 0) -> Template:
    """Compile the four feet's parameters into one cycle; the seed is unused."""
    return Template(contacts(result.fields["params"]), result.velocity)


def _foot_schema() -> dict:
    return {"type": "object", "additionalProperties": False, "required": ["frequency_hz", "offset", "duty"],
            "properties": {"frequency_hz": {"type": "number", "minimum": 0, "maximum": MAX_HZ},
                           "offset": {"type": "number", "minimum": 0, "exclusiveMaximum": 1},
                           "duty": {"type": "number", "minimum": 0, "maximum": 1}}}


SCHEMA = {"type": "object", "additionalProperties": False, "required": ["velocity", *SAYTAP_FOOT_ORDER],
          "properties": {"velocity": {"type": "number", "enum": list(VELOCITIES)},
                         **{f: _foot_schema() for f in SAYTAP_FOOT_ORDER}}}


def from_json(obj: dict) -> str:
    """The JSON form as the free-text form, so one parser checks both."""
    feet = "\n".join(f"{f}: {obj[f]['frequency_hz']} {obj[f]['offset']} {obj[f]['duty']}" for f in SAYTAP_FOOT_ORDER)
    return f"Output: {obj['velocity']}\n{feet}"


INTERFACE = register(Interface(
    name="phase",
    title="Gait parameters (Hz, phase offset, duty)",
    prompt="phase.j2",
    parse=parse,
    build=build,
    fields={"velocities": list(VELOCITIES), "feet": list(SAYTAP_FOOT_ORDER), "examples": EXAMPLES,
            "max_hz": MAX_HZ},
    schema=SCHEMA,
    from_json=from_json,
))
