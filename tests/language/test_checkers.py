"""Each checker with right and wrong cases (hand-written templates)."""

import pytest

from handwritten.answers import BOUND, ONE, PACE, STAND, TROT, ZERO, lift
from saytap_eval.language.checkers import names, run_checker
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.template import Template


def judge(cid, rows, velocity):
    c = get_command(cid)
    return run_checker(c.checker, Template.from_rows(rows, velocity), c.params)


def test_every_command_names_a_registered_checker():
    for c in all_commands():
        assert c.checker in names()


@pytest.mark.parametrize("cid,rows,v,word", [
    (10, PACE, 0.5, "diagonal"),              # wrong pairing
    (10, BOUND, 0.5, "diagonal"),
    (11, TROT, 0.5, "same-side"),
    (9, TROT, 0.5, "front legs"),
    (10, TROT, 1.0, "velocity"),              # wrong velocity
    (10, TROT, -0.5, "velocity"),
    (7, TROT, 0.5, "velocity"),
    (7, STAND, 0.0, "never lift"),            # nothing moves
    (7, [TROT[0]] * 4, 0.0, "alternate"),     # all in phase: pronking, not trotting
])
def test_gait_checker_rejects_with_a_reason(cid, rows, v, word):
    verdict = judge(cid, rows, v)
    assert verdict.verdict == "incorrect"
    assert word in verdict.reason


def test_gait_checker_names_the_differing_steps():
    rows = list(TROT)
    rows[3] = "00011111111111111000000000"  # RR shifted by 3 steps: lands 60 ms after FL
    verdict = judge(10, rows, 0.5)
    assert verdict.verdict == "incorrect"
    assert "FL and RR do not land together: FL at step 1, RR at step 4, 60 ms apart (more than tau = 40 ms)" \
        in verdict.reason


def test_gait_checker_tolerates_one_slip():
    rows = list(TROT)
    rows[3] = "11111111111111110000000000"  # RR lands one step early
    assert judge(10, rows, 0.5).correct


@pytest.mark.parametrize("i,cid", [(0, 2), (1, 3), (2, 4), (3, 5)])
def test_lift_leg_right_and_wrong_leg(i, cid):
    assert judge(cid, lift(i), 0.0).correct
    wrong = judge(cid, lift((i + 1) % 4), 0.0)
    assert wrong.verdict == "incorrect" and "must stay" in wrong.reason
    assert judge(cid, lift(i), 0.5).verdict == "incorrect"


def test_stand_still_and_stand_on_two_legs():
    assert judge(1, STAND, 0.0).correct
    assert not judge(1, STAND, 0.5).correct
    assert not judge(1, lift(0), 0.0).correct
    assert judge(23, [ZERO, ONE, ONE, ZERO], 0.0).correct
    assert not judge(23, [ONE, ZERO, ZERO, ONE], 0.0).correct  # the other diagonal


def test_suspension_needs_two_all_zero_columns_in_a_row():
    two = ["1111110000000000", "0000000011111100", "0000000011111100", "1111110000000000"]
    assert judge(21, two, 0.0).correct
    v = judge(21, TROT, 0.0)
    assert v.verdict == "incorrect" and "no suspension phase of at least 40 ms" in v.reason
    one = ["11111110000000", "00000000111111", "00000000111111", "11111110000000"]  # judge v2 accepted it
    v = judge(21, one, 0.0)
    assert v.verdict == "incorrect" and "only at step 8, never 2 steps in a row" in v.reason


def test_higher_frequency_leg():
    good = ["11111111111110000000000000", "11110000111100001111000000",
            "00000000000001111111111111", "11111111111110000000000000"]
    assert judge(22, good, 0.5).correct
    assert "FR lifts off" in judge(22, TROT, 0.5).reason
    assert not judge(22, good, 0.0).correct
    wrong_leg = [good[1], good[0], good[2], good[1]]  # FL fast instead of FR
    assert not judge(22, wrong_leg, 0.5).correct


def test_three_legs_walk():
    good = ["11111111000000001111111111", "11111111111100000000111111", "00001111111111111111000000", ZERO]
    assert judge(24, good, 0.5).correct
    assert not judge(24, good, 0.0).correct
    assert not judge(24, [good[0], good[1], ZERO, good[2]], 0.5).correct  # wrong leg in the air
    assert not judge(24, [ONE, ONE, ONE, ZERO], 0.5).correct               # standing, not walking


def test_bound_then_pace_and_wrong_order():
    head, tail = BOUND, PACE
    assert judge(25, [h + p for h, p in zip(head, tail)], 0.5).correct
    short = judge(25, [h[:13] + p[:13] for h, p in zip(head, tail)], 0.5)
    assert short.verdict == "incorrect"  # 13 steps of the bound example hold no suspension phase
    reverse = judge(25, [p + h for h, p in zip(head, tail)], 0.5)
    assert reverse.verdict == "incorrect"
    assert not judge(25, BOUND, 0.5).correct
    assert "whole template is a pace" in judge(25, PACE, 0.5).reason


def test_extended_checkers():
    assert judge(26, BOUND, 0.0).correct and not judge(26, TROT, 0.0).correct
    assert judge(27, TROT, -0.5).correct and not judge(27, TROT, 0.5).correct
    assert not judge(27, STAND, -0.5).correct
    hot = ["11110000000000", "00000001111000", "11110000000000", "00000001111000"]
    assert judge(28, hot, 1.0).correct and not judge(28, TROT, 1.0).correct
    limp = list(TROT)
    limp[2] = "00000000000000000000000011"
    assert judge(29, limp, 0.5).correct and not judge(29, TROT, 0.5).correct
    assert not judge(29, limp, -0.5).correct
    assert judge(30, BOUND, 1.0).correct and not judge(30, BOUND, 0.0).correct
    assert not judge(30, TROT, 1.0).correct


# Worked out by hand for the prompt's three examples against every command: the commands each accepts.
# The bound backward fast is also a picnic (a bound, any velocity), a back-off (backward, every foot
# steps) and hot ground (every foot steps, 12 of 26 steps = 46% on the ground, at most 50%).
ACCEPTS = {("TROT", 0.5): {10}, ("STAND", 0.0): {1}, ("BOUND", -1.0): {18, 26, 27, 28}}


def test_every_command_on_the_prompts_examples_gives_the_hand_worked_verdict():
    rows = {"TROT": TROT, "STAND": STAND, "BOUND": BOUND}
    for (name, v), accepted in ACCEPTS.items():
        got = {c.id for c in all_commands() if judge(c.id, rows[name], v).correct}
        assert got == accepted, (name, v)
        for c in all_commands():  # no verdict without a reason of its own: the reasons name what they saw
            assert judge(c.id, rows[name], v).reason.strip()


# --- issue 12: suspension share, 40 ms minimum step, equal step counts, alternation ---

def test_bound_needs_a_quarter_of_the_cycle_in_flight():
    no_flight = ["1" * 13 + "0" * 13] * 2 + ["0" * 13 + "1" * 13] * 2  # pairs swap, never all in the air
    v = judge(6, no_flight, 0.0)
    assert v.verdict == "incorrect" and "suspension" in v.reason and "0%" in v.reason
    short = ["1" * 10 + "0" * 10] * 2 + ["0" * 5 + "1" * 10 + "0" * 5] * 2  # flight at steps 16-20: 25% of 20
    assert judge(6, short, 0.0).correct
    shorter = ["1" * 10 + "0" * 10] * 2 + ["0" * 5 + "1" * 11 + "0" * 4] * 2  # flight 4/20 = 20%
    v = judge(6, shorter, 0.0)
    assert v.verdict == "incorrect" and "20%" in v.reason
    assert "31% of the cycle in flight" in judge(6, BOUND, 0.0).reason  # the prompt's example


def test_one_column_blips_are_not_steps():
    import numpy as np

    from saytap_eval.language.checkers._rows import debounce, liftoffs, steps

    blip = np.array([1] * 12 + [0] + [1] * 13)
    assert not steps(blip) and liftoffs(blip) == 0
    assert debounce(np.array([0, 1] * 6)).min() == debounce(np.array([0, 1] * 6)).max()  # only flickers: constant
    assert liftoffs(np.array([1, 1, 0, 0, 1, 0, 1, 1, 0, 0])) == 2  # the lone 0 at step 6 is absorbed
    # command 22 with FR's extra "step" a single 20 ms column (the recorded sinusoid/22/2 answer)
    rows = ["11111111111111110000000000", "00011111111100000000000001",
            "00000000111111111111111111", "11111111111111110000000000"]
    v = judge(22, rows, 0.5)
    assert v.verdict == "incorrect" and "FR lifts off 1 times" in v.reason


def test_pairs_must_step_equally_often():
    rows = ["11111111111111111000000000", "00001111111110000111111111",  # recorded ours/11/3: left 1 step, right 2
            "11111111111111111000000000", "00001111111110000111111111"]
    v = judge(11, rows, 0.5)
    assert v.verdict == "incorrect" and "do not take turns (1 and 2 per cycle)" in v.reason


def test_pairs_must_alternate_touchdowns():
    a = "110011" + "0" * 18
    b = "0" * 12 + "110011" + "0" * 6
    v = judge(7, [a, b, b, a], 0.0)  # FL-RR land at 1 and 5, FR-RL at 13 and 17: not alternating
    assert v.verdict == "incorrect" and "do not alternate" in v.reason
    v = judge(7, [a, a, a, a], 0.0)  # all four land together: a pronk
    assert v.verdict == "incorrect" and "alternate" in v.reason
