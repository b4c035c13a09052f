"""Reward terms on hand-made states (paper App. B)."""

from dataclasses import asdict

import numpy as np

from saytap_eval.sim import rewards
from saytap_eval.sim.config import RewardScales


def make(**kw):
    base = dict(v_base=np.zeros((2, 3)), w_base=np.zeros((2, 3)), cmd_vx=np.zeros(2), contact=np.ones((2, 4), bool),
                desired=np.ones((2, 4), bool), action=np.zeros((2, 12)), last_action=np.zeros((2, 12)),
                collisions=np.zeros(2), is_bound=np.zeros(2, bool))
    base.update(kw)
    return rewards.terms(**base)


def test_perfect_state_gets_full_tracking_and_no_penalty():
    t = make()
    assert np.allclose(t["lin_vel"], 1) and np.allclose(t["yaw_rate"], 1)
    for k in ("contact", "action_rate", "roll_pitch_rate", "vertical_vel", "collision", "hip"):
        assert np.allclose(t[k], 0), k


def test_velocity_error_and_lateral_velocity_reduce_tracking():
    t = make(v_base=np.array([[0.0, 0, 0], [0.5, 0.5, 0]]), cmd_vx=np.array([0.5, 0.5]))
    assert np.isclose(t["lin_vel"][0], np.exp(-1.0)) and np.isclose(t["lin_vel"][1], np.exp(-1.0))


def test_contact_mismatch_is_the_mean_over_feet():
    contact = np.array([[1, 1, 1, 1], [0, 0, 1, 1]], bool)
    assert np.allclose(make(contact=contact)["contact"], [0, 0.5])


def test_bound_is_exempt_from_base_stability_terms():
    w = np.array([[1.0, 1.0, 0], [1.0, 1.0, 0]])
    v = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    t = make(w_base=w, v_base=v, is_bound=np.array([False, True]))
    assert t["roll_pitch_rate"].tolist() == [2.0, 0.0] and t["vertical_vel"].tolist() == [1.0, 0.0]


def test_hip_and_action_rate_and_collisions():
    a = np.zeros((2, 12)); a[1, [0, 3, 6, 9]] = 0.5; a[1, 1] = 2.0
    t = make(action=a, collisions=np.array([0, 3]))
    assert np.allclose(t["hip"], [0, 2.0]) and np.allclose(t["action_rate"], [0, 5.0]) and t["collision"][1] == 3


def test_total_uses_weights_dt_and_positive_clip():
    t = make(contact=np.zeros((2, 4), bool))
    w = asdict(RewardScales())
    r = rewards.total(t, 0.02, w, only_positive=False)
    assert np.allclose(r, (1 + 0.5 - 1) * 0.02)
    t = make(contact=np.zeros((2, 4), bool), collisions=np.array([5, 5]))
    assert (rewards.total(t, 0.02, w, True) == 0).all()


def test_foot_clearance_pays_swing_feet_up_to_the_target_height():
    h = np.array([[0.0, 0.04, 0.08, 0.2], [0.1, 0.1, 0.1, 0.1], [-0.01, 0.02, 0.0, 0.0]])
    desired = np.array([[0, 0, 0, 0], [1, 1, 1, 1], [0, 0, 1, 1]], bool)
    r = rewards.foot_clearance(h, desired, target=0.08)
    # row 0: 0 + 0.5 + 1 + 1 (capped) over 4 feet; row 1: stance feet earn nothing; row 2: below the floor is 0
    np.testing.assert_allclose(r, [2.5 / 4, 0.0, 0.25 / 4])
    assert ((0 <= r) & (r <= 1)).all()


def test_foot_clearance_is_off_by_default_and_a_zero_weight_needs_no_term():
    assert RewardScales().foot_clearance == 0.0
    t = make(contact=np.zeros((2, 4), bool))
    w = asdict(RewardScales())
    assert "foot_clearance" not in t and "foot_clearance" in w  # total skips it: no KeyError
    with_term = dict(t, foot_clearance=np.array([1.0, 0.5]))
    r = rewards.total(with_term, 0.02, dict(w, foot_clearance=0.5), only_positive=False)
    np.testing.assert_allclose(r, rewards.total(t, 0.02, w, False) + 0.02 * 0.5 * np.array([1.0, 0.5]))


def test_termination_is_added_after_the_clip_and_only_on_falls():
    t = make(contact=np.zeros((2, 4), bool), collisions=np.array([5, 5]))
    w = asdict(RewardScales())
    assert w.pop("termination") == 0.0  # off by default; not a per-step term, so not given to total
    clipped = rewards.total(t, 0.02, w, only_positive=True)
    assert (clipped == 0).all()
    r = rewards.with_termination(clipped, np.array([True, False]), 0.02, -100.0)
    np.testing.assert_allclose(r, [-2.0, 0.0])  # -100 x dt: the clip cannot cancel it
    assert RewardScales().termination == 0.0
    same = rewards.with_termination(clipped, np.array([True, True]), 0.02, 0.0)
    assert same is clipped  # off: nothing changes


def test_low_height_is_the_shortfall_below_the_floor_as_a_share_of_the_margin():
    h = np.array([0.30, 0.28, 0.265, 0.25, 0.20])
    np.testing.assert_allclose(rewards.low_height(h, 0.28, 0.25), [0.0, 0.0, 0.5, 1.0, 1.0])
    assert RewardScales().low_height == 0.0  # off by default


def test_low_height_penalty_is_added_after_the_clip():
    clipped = np.zeros(2)  # a step whose clipped reward is 0 still pays the penalty
    term = rewards.low_height(np.array([0.265, 0.30]), 0.28, 0.25)
    np.testing.assert_allclose(rewards.with_penalty(clipped, term, 0.02, -100.0), [-1.0, 0.0])
    assert rewards.with_penalty(clipped, term, 0.02, 0.0) is clipped
