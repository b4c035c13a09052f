import numpy as np
import pytest

from saytap_eval.language.checkers import run_checker
from saytap_eval.language.commands import get_command
from saytap_eval.language.constants import GAITS
from saytap_eval.language.generator import generate, generate_seeded

# gait -> the "in place" command whose checker it must pass.
GAIT_COMMAND = {"BOUND": 6, "TROT": 7, "PACE": 8, "STAND_STILL": 1}


@pytest.mark.parametrize("gait", list(GAIT_COMMAND))
def test_generated_gaits_pass_their_checkers(gait):
    cmd = get_command(GAIT_COMMAND[gait])
    for seed in range(300):
        t = generate_seeded(gait, seed, 0.0)
        v = run_checker(cmd.checker, t, cmd.params)
        assert v.correct, (seed, t.rows(), v.reason)


def test_stand_3legs_lifts_exactly_one_random_foot():
    lifted = set()
    for seed in range(100):
        t = generate_seeded("STAND_3LEGS", seed)
        zero_rows = [i for i in range(4) if t.pattern[i].sum() == 0]
        assert len(zero_rows) == 1 and t.pattern.sum() == 3 * t.T
        lifted.add(zero_rows[0])
    assert lifted == {0, 1, 2, 3}


@pytest.mark.parametrize("gait", GAITS)
def test_lengths_and_ratios_follow_the_appendix(gait):
    for seed in range(200):
        t = generate_seeded(gait, seed)
        lo, hi = (12, 14) if gait == "PACE" else (24, 28)
        assert lo <= t.T <= hi
        if gait in ("TROT", "PACE"):
            ratio = t.pattern[0].mean()
            assert 0.45 <= ratio <= 0.75
        if gait == "BOUND":
            assert 0.25 <= t.pattern[0].mean() <= 0.45


def test_generator_is_deterministic_per_seed():
    for gait in GAITS:
        a = generate(gait, np.random.default_rng(7))
        b = generate(gait, np.random.default_rng(7))
        assert a == b


def test_unknown_gait_lists_the_names():
    with pytest.raises(ValueError, match="TROT"):
        generate_seeded("GALLOP", 0)
