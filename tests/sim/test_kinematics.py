"""Foot positions by numpy forward kinematics agree with MuJoCo's; the clearance term in the environment."""

from dataclasses import replace

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER  # noqa: E402
from saytap_eval.sim.a1 import FOOT_RADIUS  # noqa: E402
from saytap_eval.sim.config import RewardScales, default_config, eval_config  # noqa: E402
from saytap_eval.sim.env import A1Env  # noqa: E402
from saytap_eval.sim.kinematics import FootKinematics  # noqa: E402
from saytap_eval.sim.model import load_model  # noqa: E402


def test_foot_sites_match_mj_kinematics_on_random_poses():
    m = load_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    q = np.zeros((20, m.nq))
    q[:, 0:3] = rng.normal(0, 1, (20, 3))
    q[:, 3:7] = rng.normal(size=(20, 4))  # not normalised: MuJoCo normalises free-joint quaternions too
    q[:, 7:] = rng.uniform(-2, 2, (20, 12))
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot_site") for leg in MENAGERIE_FOOT_ORDER]
    want = []
    for row in q:
        d.qpos[:] = row
        mujoco.mj_kinematics(m, d)
        want.append(d.site_xpos[sites].copy())
    np.testing.assert_allclose(FootKinematics(m).positions(q), np.array(want), atol=1e-12)


def test_the_foot_radius_is_the_models():
    m = load_model()
    for leg in MENAGERIE_FOOT_ORDER:
        g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot")
        assert m.geom_size[g][0] == pytest.approx(FOOT_RADIUS)


def test_standing_feet_are_on_the_floor_and_a_lifted_foot_is_not():
    env = A1Env(eval_config(num_envs=1))
    for _ in range(25):
        env.step(np.zeros((1, 12)))
    fk = FootKinematics(env.model)
    h = fk.sole_heights(env.state[:, 1:1 + env.nq])[0]
    assert (np.abs(h) < 0.01).all(), h  # soles touch the floor (a few mm of contact penetration at most)
    qpos = env.state[:, 1:1 + env.nq].copy()
    qpos[0, 7 + 2] = -2.6  # FR calf folded
    lifted = fk.sole_heights(qpos)[0]
    assert lifted[0] > 0.05 and np.allclose(lifted[1:], h[1:])


def test_the_clearance_term_is_computed_only_when_switched_on():
    off = A1Env(replace(default_config(), num_envs=4))
    on = A1Env(replace(default_config(), num_envs=4, rewards=RewardScales(foot_clearance=0.5)))
    assert off._feet is None and on._feet is not None
    rng = np.random.default_rng(0)
    for _ in range(10):
        a = rng.normal(0, 0.5, (4, 12))
        _, _, _, _, info_off = off.step(a)
        _, _, _, _, info_on = on.step(a)
    assert "foot_clearance" not in info_off["terms"]
    t = info_on["terms"]["foot_clearance"]
    assert t.shape == (4,) and ((0 <= t) & (t <= 1)).all()
