"""The rollouts' raw recorder on hand-made poses and contacts: shapes, foot order, fall bookkeeping."""

import math

import numpy as np

from saytap_eval.language.template import Template
from saytap_eval.sim.record import RawRecorder

KEYS = {"desired", "realized", "vx", "pos", "yaw", "tilt", "steps", "status", "horizon"}


def quat_yaw(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]  # w, x, y, z


def qpos(x: float, yaw: float) -> np.ndarray:
    return np.array([x, 0.0, 0.3, *quat_yaw(yaw), *np.zeros(12)])


def test_arrays_before_any_step():
    ts = [Template.from_rows(["10", "01", "01", "10"]), Template.from_rows(["1", "1", "1", "0"])]
    raw = RawRecorder(ts, 3).as_dict()
    assert set(raw) == KEYS and raw["horizon"] == 3
    assert raw["desired"].dtype == np.uint8 and raw["desired"].shape == (2, 4, 3)
    # step k wants column (k + 1) mod T (metrics.desired_series), SayTap order FL, FR, RL, RR
    assert raw["desired"][0].tolist() == [[0, 1, 0], [1, 0, 1], [1, 0, 1], [0, 1, 0]]
    assert raw["desired"][1].tolist() == [[1] * 3, [1] * 3, [1] * 3, [0] * 3]
    assert raw["realized"].dtype == np.uint8 and not raw["realized"].any() and raw["realized"].shape == (2, 4, 3)
    assert np.isnan(raw["vx"]).all() and raw["pos"].shape == (2, 3, 3) and np.isnan(raw["yaw"]).all()
    assert raw["steps"].tolist() == [0, 0] and raw["status"].tolist() == ["ok", "ok"]


def test_no_templates():
    raw = RawRecorder([], 5).as_dict()
    assert raw["desired"].shape == (0, 4, 5) and raw["desired"].dtype == np.uint8
    assert raw["steps"].shape == (0,) and raw["status"].shape == (0,)


def test_batch_steps_foot_order_and_falls():
    ts = [Template.from_rows(["1"] * 4)] * 3
    rec = RawRecorder(ts, 4)
    # step 0: all three measured; robot 1 falls, robot 2 becomes unstable (which is a fall too)
    live = rec.live()
    assert live.tolist() == [0, 1, 2]
    rec.pose(0, live, np.stack([qpos(0.0, 0.0), qpos(1.0, 0.5), qpos(2.0, -0.5)]))
    contact = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [1, 1, 1, 1]], dtype=bool)  # Menagerie order FR, FL, RR, RL
    rec.after_step(0, live, np.array([0.1, 0.2, 0.3]), contact, np.array([False, True, True]),
                   np.array([False, False, True]))
    assert rec.live().tolist() == [0] and rec.any_alive()
    # step 1: one robot at a time, as the MPC's rollout records
    rec.pose(1, 0, qpos(0.5, 0.25))
    rec.after_step(1, 0, 0.4, np.array([False, True, False, True]), True, False)
    assert not rec.any_alive()
    raw = rec.as_dict()
    assert raw["steps"].tolist() == [2, 1, 1]
    assert raw["status"].tolist() == ["fell", "fell", "unstable"]
    # FR (Menagerie 0) is SayTap row 1, RR (Menagerie 2) SayTap row 3
    assert raw["realized"][0, :, 0].tolist() == [0, 1, 0, 0]
    assert raw["realized"][1, :, 0].tolist() == [0, 0, 0, 1]
    assert raw["realized"][2, :, 0].tolist() == [1, 1, 1, 1]
    assert raw["realized"][0, :, 1].tolist() == [1, 0, 1, 0]
    assert not raw["realized"][:, :, 2:].any() and not raw["realized"][1:, :, 1].any()
    np.testing.assert_allclose(raw["pos"][:, 0, 0], [0.0, 1.0, 2.0])
    np.testing.assert_allclose(raw["yaw"][:, 0], [0.0, 0.5, -0.5])
    np.testing.assert_allclose(raw["yaw"][0, 1], 0.25)
    np.testing.assert_allclose(raw["tilt"][:, 0], 0.0, atol=1e-6)  # turned about the vertical only: upright
    assert raw["vx"][0, :2].tolist() == [0.1, 0.4] and raw["vx"][1:, 0].tolist() == [0.2, 0.3]
    # a fallen robot is not recorded again: everything after its last step stays unmeasured
    assert np.isnan(raw["vx"][1:, 1:]).all() and np.isnan(raw["pos"][1:, 1:]).all() and np.isnan(raw["yaw"][0, 2:]).all()


def test_live_is_a_snapshot():
    rec = RawRecorder([Template.from_rows(["1"] * 4)] * 2, 1)
    live = rec.live()
    rec.after_step(0, live, [0.0, 0.0], np.ones((2, 4), bool), [True, False], [False, False])
    assert live.tolist() == [0, 1] and rec.live().tolist() == [1]
