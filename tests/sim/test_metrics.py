"""Closed-loop metrics on hand-made desired/realized arrays with answers worked out by hand (issue 8)."""

import numpy as np
import pytest

from saytap_eval.sim import metrics as M


def batch(*grids):
    """Stack 4 x H grids of strings ("1100", ...) into an (N, 4, H) uint8 array."""
    return np.array([[[int(c) for c in row] for row in g] for g in grids], dtype=np.uint8)


TROT = ["1100", "0011", "0011", "1100"]  # 8 ones of 16
ALL_DOWN = ["1111"] * 4
FULL = np.ones((1, 4), bool)


def test_agreement_and_chance_level_of_all_feet_down():
    d = batch(TROT)
    assert M.contact_agreement(d, d, FULL)[0] == 1.0
    assert M.contact_agreement(d, batch(ALL_DOWN), FULL)[0] == 0.5
    assert M.chance_agreement(d)[0] == 0.5
    assert M.chance_agreement(batch(ALL_DOWN))[0] == 1.0
    np.testing.assert_allclose(M.contact_agreement(d, batch(["1100", "0011", "0011", "0000"]), FULL, per_foot=True),
                               [[1, 1, 1, 0.5]])


def test_best_constant_agreement_holds_each_foot_in_its_more_frequent_state():
    # worked by hand: FL down 3 of 4 -> 0.75; FR down 1 of 4 -> held up, 0.75; RL down 2 of 4 -> 0.5;
    # RR never down -> held up, 1.0; mean 0.75. All feet down scores (3 + 1 + 2 + 0) / 16 = 0.375.
    d = batch(["1110", "0001", "1100", "0000"], TROT, ALL_DOWN, ["0000"] * 4)
    np.testing.assert_allclose(M.best_constant_agreement(d), [0.75, 0.5, 1.0, 1.0])
    np.testing.assert_allclose(M.chance_agreement(d), [0.375, 0.5, 1.0, 0.0])
    assert (M.best_constant_agreement(d) >= M.chance_agreement(d)).all()
    assert M.best_constant_agreement(d).shape == (4,)


def test_a_fall_turns_every_later_cell_into_a_mismatch():
    d = batch(TROT)
    valid = M.valid_mask(np.array([1]), 4)  # fell after the first of 4 steps
    assert valid.tolist() == [[True, False, False, False]]
    # perfect before the fall, so 4 of 16 cells agree
    assert M.contact_agreement(d, d, valid)[0] == 0.25
    # even a realized series that happens to match after the fall is not credited
    assert M.contact_agreement(d, batch(ALL_DOWN), valid)[0] == pytest.approx(2 / 16)


def test_kappa_perfect_chance_and_opposite():
    d = batch(TROT)
    assert M.contact_kappa(d, d, FULL)[0] == pytest.approx(1.0)
    # all feet down: p_o = 0.5, p_e = 0.5 * 1 + 0.5 * 0 = 0.5 -> 0
    assert M.contact_kappa(d, batch(ALL_DOWN), FULL)[0] == pytest.approx(0.0)
    assert M.contact_kappa(d, 1 - d, FULL)[0] == pytest.approx(-1.0)


def test_kappa_by_hand_on_an_unbalanced_case():
    d = batch(["1110", "1110", "1110", "1110"])  # 12 ones, 4 zeros
    r = batch(["1110", "1110", "1111", "1111"])  # two swings missed
    # p_o = 14/16; p_d1 = 12/16, p_r1 = 14/16; p_e = .75*.875 + .25*.125 = 0.6875; kappa = (.875-.6875)/.3125 = 0.6
    assert M.contact_kappa(d, r, FULL)[0] == pytest.approx(0.6)


def test_kappa_is_undefined_for_a_constant_desired_pattern():
    k = M.contact_kappa(batch(ALL_DOWN, TROT), batch(ALL_DOWN, TROT), np.ones((2, 4), bool))
    assert np.isnan(k[0]) and k[1] == pytest.approx(1.0)


def test_stance_and_swing_recall_overall_and_per_foot():
    d = batch(["1100", "1100", "0000", "1111"])
    r = batch(["1000", "1111", "0000", "1111"])
    # stance cells: FL 2 (1 kept), FR 2 (2), RL 0, RR 4 (4) -> 7/8; swing cells: FL 2 (2), FR 2 (0), RL 4 (4) -> 6/8
    assert M.stance_recall(d, r, FULL)[0] == pytest.approx(7 / 8)
    assert M.swing_recall(d, r, FULL)[0] == pytest.approx(6 / 8)
    st = M.stance_recall(d, r, FULL, per_foot=True)[0]
    sw = M.swing_recall(d, r, FULL, per_foot=True)[0]
    assert st[:2].tolist() == [0.5, 1.0] and np.isnan(st[2]) and st[3] == 1.0
    assert sw[:3].tolist() == [1.0, 0.0, 1.0] and np.isnan(sw[3])
    # the all-feet-down controller: every stance kept, no swing
    assert M.stance_recall(d, batch(ALL_DOWN), FULL)[0] == 1.0 and M.swing_recall(d, batch(ALL_DOWN), FULL)[0] == 0.0


def test_recalls_after_a_fall():
    d = batch(TROT)
    valid = M.valid_mask(np.array([2]), 4)
    # the first two columns are perfect (4 stance, 4 swing cells); the rest count as mismatches
    assert M.stance_recall(d, d, valid)[0] == 0.5 and M.swing_recall(d, d, valid)[0] == 0.5


def test_fall_time():
    t = M.fall_time_s(np.array([50, 500]), np.array([True, False]), 0.02)
    assert t[0] == pytest.approx(1.0) and np.isnan(t[1])


def test_desired_series_follows_the_env_phase():
    pat = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    # step k wants column (k + 1) mod T
    assert M.desired_series(pat, 4)[:, 0].tolist() == [0, 1, 0, 1]
    assert M.desired_series(pat, 4)[0].tolist() == [0, 0, 1, 0]


def test_yaw_from_quaternion():
    a = np.radians([0.0, 30.0, -170.0])
    q = np.stack([np.cos(a / 2), 0 * a, 0 * a, np.sin(a / 2)], axis=1)
    np.testing.assert_allclose(M.yaw_from_quat(q), a, atol=1e-12)


def test_heading_drift_skips_the_first_second_and_unwraps():
    H, settle = 10, 2
    yaw = np.zeros((3, H))
    yaw[0] = np.linspace(0, 0.9, H)  # 0.1 rad per step
    yaw[1] = np.radians(np.linspace(170, 260, H))  # turns past +-180 degrees: 10 degrees per step
    yaw[1] = np.arctan2(np.sin(yaw[1]), np.cos(yaw[1]))
    valid = M.valid_mask(np.array([H, H, 2]), H)
    h = M.heading_drift_deg(yaw, valid, settle)
    assert h[0] == pytest.approx(np.degrees(0.7))  # steps 2..9
    assert h[1] == pytest.approx(70.0)
    assert np.isnan(h[2])  # fell before the settling time was over


def test_heading_drift_stops_at_the_fall():
    yaw = np.linspace(0, 0.9, 10)[None, :]
    assert M.heading_drift_deg(yaw, M.valid_mask(np.array([5]), 10), 1)[0] == pytest.approx(np.degrees(0.3))


def test_lateral_drift_in_the_starting_heading_frame():
    H = 5
    pos = np.zeros((3, H, 3))
    yaw = np.zeros((3, H))
    pos[0, :, 0] = np.arange(H)  # straight ahead along world x, heading 0
    pos[1, :, 1] = np.arange(H) * 0.5  # drifts left along world y, heading 0
    yaw[2] = np.pi / 2  # faces world +y; moving along world +x is drifting to its right
    pos[2, :, 0] = np.arange(H)
    d = M.lateral_drift_m(pos, yaw, np.ones((3, H), bool))
    np.testing.assert_allclose(d, [0.0, 2.0, -4.0], atol=1e-12)
    d = M.lateral_drift_m(pos, yaw, M.valid_mask(np.array([5, 3, 0]), H))
    assert d[1] == pytest.approx(1.0) and np.isnan(d[2])


def test_mean_vx_after_settling_and_error():
    vx = np.array([[9.0, 9.0, 1.0, 0.0, 5.0], [9.0, 0.5, 0.5, np.nan, 0.5]])
    valid = M.valid_mask(np.array([4, 5]), 5)
    m = M.mean_vx(vx, valid, 2)
    np.testing.assert_allclose(m, [0.5, 0.5])
    np.testing.assert_allclose(M.vx_error(m, np.array([1.0, -0.5])), [0.5, 1.0])
    assert np.isnan(M.mean_vx(vx, M.valid_mask(np.array([2, 1]), 5), 2)).all()


def test_tilt_is_the_angle_of_the_up_axis_whatever_the_heading():
    half = np.radians(15.0)
    roll30 = [np.cos(half), np.sin(half), 0.0, 0.0]
    pitch30_yawed = [np.cos(half) * np.cos(0.4), -np.sin(half) * np.sin(0.4), np.sin(half) * np.cos(0.4),
                     np.cos(half) * np.sin(0.4)]  # yaw 0.8 rad, then pitch 30 deg about the body's y axis
    np.testing.assert_allclose(M.tilt_from_quat(np.array([[1.0, 0, 0, 0], roll30, pitch30_yawed])), [0.0, 30.0, 30.0],
                               atol=1e-9)
