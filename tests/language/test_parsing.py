"""Velocities are plain decimals: anything else is a noanswer with a reason, never a silent 0 or 1."""

import pytest

from handwritten.answers import CORRECT_OURS
from saytap_eval.language.commands import get_command
from saytap_eval.language.judge import evaluate
from saytap_eval.language.parsing import find_velocity, read_velocity

ANSWER = CORRECT_OURS[22]  # a correct answer at velocity 0.5
ROWS = ANSWER.replace("Output: 0.5\n", "")


@pytest.mark.parametrize("value", ["0,5", "0.5e3", "1/2", "1.0.5", "1,000", "5e-1", "0x1"])
def test_a_velocity_that_is_not_a_plain_decimal_is_a_noanswer_with_a_reason(value):
    ev = evaluate("ours", get_command(22), ANSWER.replace("Output: 0.5", f"Output: {value}"))
    assert ev.verdict == "noanswer"
    assert f"velocity {value!r} is not a plain decimal" in ev.reason
    v, why = read_velocity(f"Output: {value}")
    assert v is None and why


@pytest.mark.parametrize("text,value", [
    ("Output: 0.5", 0.5), ("Output: -1.0", -1.0), ("Output: **0.5**", 0.5), ("Output: `1`", 1.0),
    ("Output: 0.5.", 0.5), ("Output: 0.5, trotting", 0.5), ("Output: 0.5 m/s", 0.5), ("Output: 0.5m/s", 0.5),
    ("Output: +1", 1.0), ("Output: .5", 0.5), ("The velocity is 0.5, so", 0.5), ("output:0.0", 0.0),
])
def test_plain_decimals_still_read(text, value):
    assert read_velocity(text) == (value, None) and find_velocity(text) == value


def test_plain_decimal_answer_is_judged():
    assert "Output: 0.5\n" in ANSWER and evaluate("ours", get_command(22), ANSWER).verdict == "correct"
    assert evaluate("gait", get_command(4), "Output: 0,5\nGait: TROT").verdict == "noanswer"


def test_no_velocity_is_still_its_own_reason():
    assert read_velocity("FL: 1") == (None, None)
    assert "no velocity found" in evaluate("ours", get_command(22), ROWS).reason
