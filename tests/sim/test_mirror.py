"""Left-right mirror maps: involutions that swap FL<->FR and RL<->RR and flip lateral signs."""

from dataclasses import replace

import numpy as np
import pytest

from saytap_eval.sim.mirror import OBS_DIM, mirror_act, mirror_obs
from saytap_eval.sim.obs import ObsOptions


def test_maps_are_their_own_inverse():
    x = np.random.default_rng(0).normal(size=(7, OBS_DIM))
    a = np.random.default_rng(1).normal(size=(7, 12))
    np.testing.assert_allclose(mirror_obs(mirror_obs(x)), x)
    np.testing.assert_allclose(mirror_act(mirror_act(a)), a)


def test_action_swaps_legs_and_flips_hips():
    a = np.arange(12, dtype=float) + 1  # FR(1,2,3) FL(4,5,6) RR(7,8,9) RL(10,11,12)
    m = mirror_act(a)
    assert m.tolist() == [-4, 5, 6, -1, 2, 3, -10, 11, 12, -7, 8, 9]


def test_observation_lateral_signs_and_contacts():
    x = np.zeros(OBS_DIM)
    x[0:3] = [1, 2, 3]      # angular velocity
    x[3:6] = [0.1, 0.2, -1]  # gravity
    x[6:9] = [1.0, 0.3, 0.2]  # command
    x[45:49] = [1, 0, 0, 0]  # desired contacts, step 1: FR only
    m = mirror_obs(x)
    assert m[0:3].tolist() == [-1, 2, -3] and m[3:6].tolist() == [0.1, -0.2, -1] and m[6:9].tolist() == [1.0, -0.3, -0.2]
    assert m[45:49].tolist() == [0, 1, 0, 0]  # FL only


def test_a_longer_window_and_the_phase_mirror_consistently():
    from saytap_eval.sim.obs import ObsOptions

    opts = ObsOptions(8, True)
    x = np.random.default_rng(2).normal(size=(3, opts.dim))
    m = mirror_obs(x)  # the options are read from the width
    np.testing.assert_allclose(mirror_obs(m), x)
    np.testing.assert_array_equal(m[:, :65], mirror_obs(x[:, :65]))  # the first 5 steps as in the paper's layout
    last = 45 + 4 * 7  # step t+8: FR, FL, RR, RL -> FL, FR, RL, RR
    np.testing.assert_array_equal(m[:, last:last + 4], x[:, [last + 1, last, last + 3, last + 2]])
    np.testing.assert_array_equal(m[:, 77:79], x[:, 77:79])  # the cycle position is the same in a mirror


def test_the_mirrored_observation_is_the_mirrored_templates_observation():
    pytest.importorskip("mujoco")
    from saytap_eval.language.template import Template
    from saytap_eval.sim.config import eval_config
    from saytap_eval.sim.env import A1Env

    rows = ["1100110", "0011001", "1110000", "0000111"]  # FL, FR, RL, RR: every foot different
    mirrored = [rows[1], rows[0], rows[3], rows[2]]  # left and right legs trade places
    cfg = replace(eval_config(num_envs=1), look_ahead=11, phase_input=True)
    a = A1Env(cfg, fixed_templates=[Template.from_rows(rows, 0.0)])
    b = A1Env(cfg, fixed_templates=[Template.from_rows(mirrored, 0.0)])
    for _ in range(3):
        oa, ob = a.observe()[0], b.observe()[0]
        np.testing.assert_array_equal(mirror_obs(oa)[:, 45:], ob[:, 45:])  # window and phase (the state differs)
        a.step(np.zeros((1, 12)))
        b.step(np.zeros((1, 12)))


def test_history_frames_mirror_as_the_values_they_repeat():
    from saytap_eval.sim.obs import PROPRIO

    opts = ObsOptions(16, True, False, 2)
    s = np.random.default_rng(3).normal(size=(5, opts.dim))
    m = mirror_obs(s, opts)
    np.testing.assert_allclose(mirror_obs(m, opts), s)
    # a frame of the past, mirrored, is the mirror of an observation whose current values were that frame
    now = s.copy()
    now[:, list(PROPRIO)] = s[:, 111 + 42:111 + 84]
    np.testing.assert_allclose(m[:, 111 + 42:111 + 84], mirror_obs(now, opts)[:, list(PROPRIO)])
