"""SayTap's own interface: the model writes the contact pattern itself (paper Sec. 3.1)."""

from __future__ import annotations

from ..constants import SAYTAP_FOOT_ORDER, VELOCITIES
from ..parsing import ParseResult, find_velocity, labelled_block
from ..template import Template
from . import Interface, register

# The three examples of the paper's prompt (reference sheet, section 2), exactly.
EXAMPLES = [
    {"input": "Trot slowly", "velocity": 0.5, "rows": {
        "FL": "11111111111111111000000000", "FR": "00000000011111111111111111",
        "RL": "00000000011111111111111111", "RR": "11111111111111111000000000"}},
    {"input": "Bound in place", "velocity": 0.0, "rows": {
        "FL": "11111111111100000000000000", "FR": "11111111111100000000000000",
        "RL": "00000011111111111100000000", "RR": "00000011111111111100000000"}},
    {"input": "Pace backward fast", "velocity": -1.0, "rows": {
        "FL": "11111111100001111111110000", "FR": "00001111111110000111111111",
        "RL": "11111111100001111111110000", "RR": "00001111111110000111111111"}},
]


def parse(text: str) -> ParseResult:
    """Read ``Output: <v>`` and four labelled rows of bits; spaces inside a row are ignored."""
    if not text or not text.strip():
        return ParseResult(error="empty answer")
    rows, err = labelled_block(text)
    if err:
        return ParseResult(error=err)
    clean: dict[str, str] = {}
    for foot in SAYTAP_FOOT_ORDER:
        bits = rows[foot].replace(" ", "")
        bad = sorted(set(bits) - {"0", "1"})
        if bad:
            return ParseResult(error=f"row {foot} holds characters other than 0/1: {''.join(bad)!r}")
        clean[foot] = bits
    lengths = {f: len(b) for f, b in clean.items()}
    if len(set(lengths.values())) != 1:
        return ParseResult(error=f"rows have unequal lengths: {lengths}")
    velocity = find_velocity(text)
    if velocity is None:
        return ParseResult(error="no velocity found (expected a line 'Output: <velocity>')")
    return ParseResult(velocity=velocity, fields={"rows": [clean[f] for f in SAYTAP_FOOT_ORDER]})


def build(result: ParseResult, seed: int = 0) -> Template:
    """The rows are the template; the seed is unused."""
    return Template.from_rows(result.fields["rows"], result.velocity)


INTERFACE = register(Interface(
    name="ours",
    title="SayTap (contact pattern)",
    prompt="ours.j2",
    parse=parse,
    build=build,
    fields={"velocities": list(VELOCITIES), "feet": list(SAYTAP_FOOT_ORDER), "examples": EXAMPLES},
))
