"""Left-right mirror maps: involutions that swap FL<->FR and RL<->RR and flip lateral signs."""

import numpy as np

from saytap_eval.sim.mirror import OBS_DIM, mirror_act, mirror_obs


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
