"""Every registered interface: prompt renders, hand-written answers round-trip, bad text is noanswer."""

import pytest

from handwritten.answers import (
    CORRECT_OURS,
    GAIT_ANSWERS,
    MALFORMED,
    PHASE_ANSWERS,
    SINUSOID_ANSWERS,
    TROT,
    TROT_SUSPENSION_40MS,
    ours,
)
from language.overruled import OVERRULED
from saytap_eval.language import interfaces
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.judge import derive_seed, evaluate
from saytap_eval.language.prompts import render, version


@pytest.mark.parametrize("name", interfaces.names())
@pytest.mark.parametrize("cmd", all_commands(), ids=lambda c: str(c.id))
def test_prompt_renders_with_the_command_last(name, cmd):
    text = render(name, cmd.text)
    assert text.rstrip().endswith(f"Input: {cmd.text}")
    assert "Gait definitions" in text and "Examples" in text
    assert version(text) == version(render(name, cmd.text))


@pytest.mark.parametrize("name", interfaces.names())
def test_prompt_holds_the_three_examples(name):
    text = render(name, "Stand still")
    for ex in ("Trot slowly", "Bound in place", "Pace backward fast"):
        assert f"Input: {ex}" in text
    assert "-1.0, -0.5, 0.0, 0.5, 1.0" in text


def test_prompt_versions_differ_between_commands_and_interfaces():
    ids = {version(render(n, c.text)) for n in interfaces.names() for c in all_commands()}
    assert len(ids) == len(interfaces.names()) * len(all_commands())


def test_unknown_interface_lists_names():
    with pytest.raises(KeyError, match="ours, gait, sinusoid, phase"):
        interfaces.get_interface("nope")


@pytest.mark.parametrize("cmd", [pytest.param(c, marks=pytest.mark.xfail(strict=True, reason=OVERRULED[c.id]))
                                 if c.id in OVERRULED else c for c in all_commands()], ids=lambda c: str(c.id))
def test_ours_round_trip_every_command(cmd):
    ev = evaluate("ours", cmd, CORRECT_OURS[cmd.id])
    assert ev.verdict == "correct", ev.reason


def test_the_corrected_suspension_answer_is_correct():
    ev = evaluate("ours", get_command(21), TROT_SUSPENSION_40MS)
    assert ev.verdict == "correct" and "all feet in the air at steps 7-8, 15-16" in ev.reason


@pytest.mark.parametrize("cid,text,expected", GAIT_ANSWERS)
def test_gait_round_trip(cid, text, expected):
    ev = evaluate("gait", get_command(cid), text, seed=derive_seed("gait", cid, 0))
    assert ev.verdict == expected, ev.reason


@pytest.mark.parametrize("cid,text,expected", SINUSOID_ANSWERS)
def test_sinusoid_round_trip(cid, text, expected):
    ev = evaluate("sinusoid", get_command(cid), text)
    assert ev.verdict == expected, ev.reason


def test_gait_builder_is_reproducible_from_the_seed():
    cmd = get_command(10)
    a = evaluate("gait", cmd, "Output: 0.5\nGait: TROT", seed=derive_seed("gait", 10, 3))
    b = evaluate("gait", cmd, "Output: 0.5\nGait: TROT", seed=derive_seed("gait", 10, 3))
    assert a.template == b.template


def test_seeds_differ_per_trial():
    assert len({derive_seed("gait", 10, k) for k in range(5)}) == 5


@pytest.mark.parametrize("name", interfaces.names())
@pytest.mark.parametrize("case", list(MALFORMED))
def test_malformed_answers_are_noanswer_with_reason(name, case):
    ev = evaluate(name, get_command(10), MALFORMED[case])
    assert ev.verdict == "noanswer" and ev.reason, (case, ev)


def test_malformed_reasons_say_what_is_wrong():
    cmd = get_command(10)
    assert "no foot rows" in evaluate("ours", cmd, MALFORMED["no pattern"]).reason
    assert "found 3 rows" in evaluate("ours", cmd, MALFORMED["three rows"]).reason
    assert "found 5 rows" in evaluate("ours", cmd, MALFORMED["five rows"]).reason
    assert "unequal lengths" in evaluate("ours", cmd, MALFORMED["ragged rows"]).reason
    assert "other than 0/1" in evaluate("ours", cmd, MALFORMED["non-binary"]).reason
    assert "no velocity" in evaluate("ours", cmd, MALFORMED["missing velocity"]).reason
    assert "empty" in evaluate("ours", cmd, MALFORMED["empty text"]).reason


def test_parser_reads_fenced_and_bare_answers_alike():
    cmd = get_command(10)
    with_prose = evaluate("ours", cmd, ours(0.5, TROT, prose=True)).template
    assert with_prose == evaluate("ours", cmd, ours(0.5, TROT, prose=False)).template


@pytest.mark.parametrize("cid,text,expected", PHASE_ANSWERS)
def test_phase_round_trip(cid, text, expected):
    ev = evaluate("phase", get_command(cid), text)
    assert ev.verdict == expected, ev.reason


def test_phase_examples_compile_to_the_prompt_templates():
    """The phase prompt's three examples are the SayTap examples in Hz / offset / duty (issue 12)."""
    import numpy as np

    from saytap_eval.language.interfaces import ours as ours_iface
    from saytap_eval.language.interfaces import phase

    for ex, saytap in zip(phase.EXAMPLES, ours_iface.EXAMPLES):
        assert ex["input"] == saytap["input"] and ex["velocity"] == saytap["velocity"]
        params = [[float(x) for x in ex["params"][f].split()] for f in ("FL", "FR", "RL", "RR")]
        got = phase.contacts(params)
        want = np.array([[int(ch) for ch in saytap["rows"][f]] for f in ("FL", "FR", "RL", "RR")])
        assert want.shape[1] % got.shape[1] == 0  # the pace compiles to one 13-step cycle of the 26-step example
        assert (np.tile(got, (1, want.shape[1] // got.shape[1])) == want).all(), ex["input"]


def test_phase_cycle_length_follows_the_frequencies():
    from saytap_eval.language.interfaces.phase import DEFAULT_T, cycle_length

    assert cycle_length([2.0] * 4, [0.5] * 4) == 25          # 50 Hz / 2 Hz
    assert cycle_length([2.0, 3.0, 2.0, 2.0], [0.5] * 4) == 50  # 2 and 3 cycles per second share 1 s
    assert cycle_length([0.0, 2.0, 2.0, 2.0], [0.5, 1.0, 0.0, 1.0]) == DEFAULT_T  # nothing steps
    assert cycle_length([0.25] * 4, [0.5] * 4) == 200         # the longest cycle allowed (4 s)
