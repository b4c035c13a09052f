"""SayTap's own interface: the model writes the contact pattern itself (paper Sec. 3.1)."""

from __future__ import annotations

from saytap_eval.language.constants import MAX_T, SAYTAP_FOOT_ORDER, VELOCITIES
from saytap_eval.language.interfaces.base import Interface, register
from saytap_eval.language.parsing import ParseResult, parse_labelled
from saytap_eval.language.template import Template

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


def _read_row(foot: str, raw: str) -> tuple[str, str | None]:
    bits = raw.replace(" ", "")
    bad = sorted(set(bits) - {"0", "1"})
    if bad:
        return bits, f"row {foot} holds characters other than 0/1: {''.join(bad)!r}"
    return bits, None


def _same_length(rows: list[str]) -> str | None:
    lengths = {f: len(b) for f, b in zip(SAYTAP_FOOT_ORDER, rows)}
    return None if len(set(lengths.values())) == 1 else f"rows have unequal lengths: {lengths}"


def parse(text: str) -> ParseResult:
    """Read ``Output: <v>`` and four labelled rows of bits; spaces inside a row are ignored."""
    return parse_labelled(text, "rows", _read_row, _same_length)


def build(result: ParseResult, seed: int = 0) -> Template:
    """The rows are the template; the seed is unused."""
    return Template.from_rows(result.fields["rows"], result.velocity)


SCHEMA = {"type": "object", "additionalProperties": False, "required": ["velocity", *SAYTAP_FOOT_ORDER],
          "properties": {"velocity": {"type": "number", "enum": list(VELOCITIES)},
                         # the length bound keeps a grammar-constrained decoder from writing bits until max_tokens
                         **{f: {"type": "string", "pattern": f"^[01]{{1,{MAX_T}}}$"} for f in SAYTAP_FOOT_ORDER}}}


def from_json(obj: dict) -> str:
    """The JSON form as the free-text form, so one parser checks both."""
    return f"Output: {obj['velocity']}\n" + "\n".join(f"{f}: {obj[f]}" for f in SAYTAP_FOOT_ORDER)


INTERFACE = register(Interface(
    name="ours",
    title="SayTap (contact pattern)",
    prompt="ours.j2",
    parse=parse,
    build=build,
    fields={"velocities": list(VELOCITIES), "feet": list(SAYTAP_FOOT_ORDER), "examples": EXAMPLES},
    schema=SCHEMA,
    from_json=from_json,
))
