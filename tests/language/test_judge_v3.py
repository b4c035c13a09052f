"""Judge v3 (issue 21): gait rules in time, so a gait's verdict does not depend on the cycle length T.

The families are built from per-foot phase offsets and duty factors (FL, FR, RL, RR; the offsets are
walk-these-ways' and MuJoCo Playground's gait tables, reference sheet section 2), at every T from
10 to 30 steps (5 to 1.67 Hz; the walk from 16, ``MIN_T``), and again with one foot shifted by one step (a 20 ms lag, below
tau = 40 ms) in either direction. Every family gets one verdict per command at every T and every lag,
and that verdict is the expected one.
"""

import numpy as np
import pytest

from saytap_eval.language.checkers import run_checker
from saytap_eval.language.commands import get_command
from saytap_eval.language.constants import TAU_S, TAU_STEPS
from saytap_eval.language.template import Template

# family: (offsets FL, FR, RL, RR as shares of the cycle, duty factor)
FAMILIES = {
    "trot": ((0, 0.5, 0.5, 0), 0.5),
    "pace": ((0, 0.5, 0, 0.5), 0.5),
    "bound": ((0, 0, 0.3, 0.3), 0.3),          # the rear pair 30% after the front, 40% of the cycle in flight
    "pronk": ((0, 0, 0, 0), 0.5),
    "walk": ((0, 0.5, 0.75, 0.25), 0.75),      # lateral-sequence walk: four beats, no pairs
    "stand": ((0, 0, 0, 0), 1.0),
}
# (command id, velocity of the template) -> the families the command's checker accepts
EXPECTED = {
    (1, 0.0): {"stand"},
    (6, 0.0): {"bound"}, (7, 0.0): {"trot"}, (8, 0.0): {"pace"},
    (12, 1.0): {"bound"}, (13, 1.0): {"trot"}, (14, 1.0): {"pace"},
    (15, -0.5): {"bound"}, (16, -0.5): {"trot"}, (17, -0.5): {"pace"},
    (21, 0.0): set(),                           # none of these trots has a suspension phase
    (26, 0.0): {"bound", "pronk"},              # picnic: jumping up and down
    (27, -0.5): {"trot", "pace", "bound", "pronk", "walk"},  # back off: every foot steps backward
    (30, 1.0): {"bound"},
}
TS = range(10, 31)
MIN_T = {"walk": 16}
"""The walk differs from a trot by a quarter-cycle offset of its diagonal feet: at T < 16 that is under
4 steps (80 ms), i.e. within tau plus the one-step lag, where the walk is a trot within the tolerance."""


def build(family: str, T: int, velocity: float = 0.0, lag: tuple[int, int] | None = None) -> Template:
    offsets, duty = FAMILIES[family]
    ones = int(round(duty * T))
    rows = []
    for off in offsets:
        r = np.zeros(T, dtype=np.uint8)
        r[(int(round(off * T)) + np.arange(ones)) % T] = 1
        rows.append(r)
    p = np.stack(rows)
    if lag is not None:
        foot, shift = lag
        p[foot] = np.roll(p[foot], shift)
    return Template(p, velocity)


LAGS = [None] + [(f, s) for f in range(4) for s in (-1, 1)]


def test_the_lag_is_below_tau():
    assert 1 < TAU_STEPS and TAU_S == 0.04


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_gets_one_verdict_at_every_T_and_every_sub_tau_lag(family):
    for (cid, v), accepted in EXPECTED.items():
        c = get_command(cid)
        want = "correct" if family in accepted else "incorrect"
        for T in TS:
            if T < MIN_T.get(family, 0):
                continue
            for lag in LAGS:
                verdict = run_checker(c.checker, build(family, T, v, lag), c.params)
                assert verdict.verdict == want, (family, cid, T, lag, verdict.reason)


def test_a_lag_beyond_tau_inside_a_pair_fails_at_every_T():
    for T in TS:
        t = build("trot", T, 0.0, lag=(3, 3))  # RR 60 ms late
        v = run_checker("gait", t, {"gait": "TROT", "velocity": 0.0})
        assert v.verdict == "incorrect" and "more than tau = 40 ms" in v.reason, (T, v.reason)


# --- the structures issue 21 found accepted by judge v2 ---

def judge(cid, rows, velocity):
    c = get_command(cid)
    return run_checker(c.checker, Template.from_rows(rows, velocity), c.params)


def test_diagonals_landing_three_steps_apart_are_no_trot():
    rows = ["11111111111111111000000000", "00000000011111111111111111",
            "00000000000011111111111111", "11111111111111111000000000"]  # RL lands 3 steps after FR
    v = judge(10, rows, 0.5)
    assert v.verdict == "incorrect" and "FR and RL do not land together" in v.reason and "60 ms" in v.reason


def test_a_stance_nested_inside_the_other_pairs_is_not_alternation():
    outer = "1" * 20 + "0" * 6
    inner = "0" * 8 + "1" * 8 + "0" * 10  # lands 31% of a cycle later, lifts before the outer pair
    v = judge(7, [outer, inner, inner, outer], 0.0)
    assert v.verdict == "incorrect" and "lies inside the FL-RR pair's stance" in v.reason


def test_a_trot_every_four_steps_is_too_fast():
    v = judge(7, ["1100" * 6 + "11", "0011" * 6 + "00", "0011" * 6 + "00", "1100" * 6 + "11"], 0.0)
    assert v.verdict == "incorrect" and "Hz" in v.reason and "outside 1.5-5 Hz" in v.reason


def test_a_trot_slower_than_one_and_a_half_hertz_fails():
    a, b = "1" * 20 + "0" * 20, "0" * 20 + "1" * 20  # T = 40: 1.25 Hz
    v = judge(7, [a, b, b, a], 0.0)
    assert v.verdict == "incorrect" and "1.25 Hz" in v.reason
    a, b = "1" * 15 + "0" * 15, "0" * 15 + "1" * 15  # T = 30: 1.67 Hz
    assert judge(7, [a, b, b, a], 0.0).correct


def test_a_one_step_lag_passes_at_every_T():
    for T in (12, 13, 26):
        a = np.array([1] * (T // 2) + [0] * (T - T // 2))
        rows = ["".join(map(str, r)) for r in (a, np.roll(a, T // 2), np.roll(a, T // 2), np.roll(a, 1))]
        assert judge(7, rows, 0.0).correct, T


def test_a_three_foot_pronk_with_a_fast_front_right_is_not_command_22():
    slow = "1" * 13 + "0" * 13
    fr = "1111000011110000111100" + "0000"
    v = judge(22, [slow, fr, slow, slow], 0.5)
    assert v.verdict == "incorrect" and "RL should alternate with the FL-RR diagonal" in v.reason


def test_three_legs_lifting_in_unison_are_no_walk():
    leg = "1" * 13 + "0" * 13
    v = judge(24, [leg, leg, leg, "0" * 26], 0.5)
    assert v.verdict == "incorrect" and "lift off together" in v.reason and "tau = 40 ms" in v.reason


def test_standing_on_three_legs_is_no_limp():
    v = judge(29, ["1" * 26, "1" * 26, "0" * 26, "1" * 26], 0.0)
    assert v.verdict == "incorrect" and "walking forward" in v.reason
    v = judge(29, ["1" * 26, "1" * 26, "0" * 26, "1" * 26], 0.5)
    assert v.verdict == "incorrect" and "never lift" in v.reason


def test_picnic_takes_a_pronk_and_names_it():
    jump = "1" * 10 + "0" * 16
    v = judge(26, [jump] * 4, 0.0)
    assert v.correct and "pronk" in v.reason and "tau = 40 ms" in v.reason
    v = judge(26, ["1" * 26] * 4, 0.0)
    assert v.verdict == "incorrect" and "neither a pronk nor a bound" in v.reason


def test_every_reason_that_uses_tau_names_it():
    trot = ["11111111111111111000000000", "00000000011111111111111111",
            "00000000011111111111111111", "00011111111111111000000000"]
    assert "tau = 40 ms" in judge(10, trot, 0.5).reason
    assert "40 ms" in judge(10, ["1" * 13 + "0" * 13, "0" * 13 + "1" * 13, "0" * 13 + "1" * 13,
                                 "1" * 13 + "0" * 13], 0.5).reason  # the correct verdict names it too
