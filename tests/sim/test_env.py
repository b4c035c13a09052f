"""The batched environment: shapes, no NaN under random actions, determinism, foot order, resets."""

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("mujoco")

from saytap_eval.language.constants import GAITS  # noqa: E402
from saytap_eval.language.template import Template  # noqa: E402
from saytap_eval.sim.config import default_config, eval_config  # noqa: E402
from saytap_eval.sim.env import A1Env  # noqa: E402


def test_reset_and_step_shapes():
    env = A1Env(replace(default_config(), num_envs=8))
    obs, critic = env.observe()
    assert obs.shape == (8, 65) and critic.shape == (8, 68)
    obs, critic, rew, done, info = env.step(np.zeros((8, 12)))
    assert obs.shape == (8, 65) and rew.shape == (8,) and done.shape == (8,)
    assert info["contact"].shape == (8, 4)


def test_no_nan_under_random_actions():
    env = A1Env(replace(default_config(), num_envs=16, seed=3))
    rng = np.random.default_rng(0)
    for _ in range(100):
        obs, critic, rew, done, info = env.step(rng.normal(0, 3, (16, 12)))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()


def test_same_seed_same_trajectory():
    def run():
        env = A1Env(replace(default_config(), num_envs=6, seed=11))
        rng = np.random.default_rng(5)
        out = []
        for _ in range(30):
            obs, _, rew, _, _ = env.step(rng.normal(0, 1, (6, 12)))
            out.append(obs.copy())
        return np.array(out)
    np.testing.assert_array_equal(run(), run())


def test_desired_window_follows_the_template_in_menagerie_order():
    # FL alone on the ground: in Menagerie order (FR, FL, RR, RL) that is slot 1.
    t = Template.from_rows(["11111", "00000", "00000", "00000"], 0.0)
    env = A1Env(eval_config(num_envs=1), fixed_templates=[t])
    w = env.desired_window()[0]  # (5 steps, 4 feet)
    assert (w[:, 1] == 1).all() and w[:, [0, 2, 3]].sum() == 0
    obs, _ = env.observe()
    np.testing.assert_array_equal(obs[0, 45:65].reshape(5, 4), w)


def test_contacts_come_back_in_saytap_order():
    env = A1Env(eval_config(num_envs=1))
    env.contact[:] = np.array([[True, False, False, False]])  # FR in Menagerie order
    assert env.contacts_saytap()[0].tolist() == [False, True, False, False]  # FR is SayTap's second row


def test_gaits_stay_balanced():
    env = A1Env(replace(default_config(), num_envs=50, seed=1))
    counts = np.bincount(env.gait, minlength=len(GAITS))
    assert counts.max() - counts.min() <= 1


def test_standing_robot_reports_four_contacts_and_low_trunk_ends_episode():
    env = A1Env(eval_config(num_envs=2))
    for _ in range(25):
        _, _, _, done, info = env.step(np.zeros((2, 12)))
    assert info["contact"].all()
    env.state[0, 3] = 0.1  # trunk z (state index 0 is time)
    _, _, _, done, info = env.step(np.zeros((2, 12)))
    assert done[0] and info["fell"][0] and not info["fell"][1]


def test_fall_penalty_lands_on_the_robot_that_falls():
    cfg = eval_config(num_envs=2)
    plain, penalised = A1Env(cfg), A1Env(replace(cfg, rewards=replace(cfg.rewards, termination=-100.0)))
    for env in (plain, penalised):
        for _ in range(5):
            env.step(np.zeros((2, 12)))
        env.state[0, 3] = 0.1  # robot 0's trunk on the floor
    _, _, r_plain, _, _ = plain.step(np.zeros((2, 12)))
    _, _, r_pen, _, info = penalised.step(np.zeros((2, 12)))
    assert info["fell"].tolist() == [True, False]
    np.testing.assert_allclose(r_pen - r_plain, [-100.0 * 0.02, 0.0], atol=1e-6)


def test_low_trunk_penalty_lands_on_the_low_robot_only():
    cfg = eval_config(num_envs=2)
    plain = A1Env(cfg)
    penalised = A1Env(replace(cfg, height_floor=0.29, rewards=replace(cfg.rewards, low_height=-100.0)))
    for env in (plain, penalised):
        for _ in range(5):
            env.step(np.zeros((2, 12)))
        env.state[0, 3] = 0.26  # robot 0's trunk sunk toward the fall height, not below it
        env.state[1, 3] = 0.33  # robot 1's well above the floor (the zero-action pose sags to 0.26 m)
    _, _, r_plain, _, _ = plain.step(np.zeros((2, 12)))
    _, _, r_pen, _, info = penalised.step(np.zeros((2, 12)))
    assert not info["fell"].any() and 0 < info["terms"]["low_height"][0] < 1
    assert info["terms"]["low_height"][1] == 0.0
    np.testing.assert_allclose(r_pen - r_plain, -100.0 * 0.02 * info["terms"]["low_height"], atol=1e-6)
    with pytest.raises(ValueError, match="height_floor"):
        replace(penalised.cfg, height_floor=0.25)  # at the fall height the penalty would have no margin


def test_mix_in_gives_a_pooled_family_its_pool_and_leaves_the_others_drawn():
    """``A1Env.mix_in`` (hard draws): at share 1 every robot of a pooled family gets a pool template,
    the family balance is kept, and the other families are fresh draws; bad pools are refused."""
    from saytap_eval.sim import patterns

    cfg = replace(default_config(), num_envs=40, seed=3)
    env = A1Env(cfg)
    hard = patterns.build("TROT", 17, 0.5, 1.0)
    env.mix_in({"TROT": [hard]}, 1.0)
    env.reset(np.arange(env.N))
    trot = env.families.index("TROT")
    counts = np.bincount(env.gait, minlength=len(env.families))
    assert counts.max() - counts.min() <= 1  # the balance is the same as without a pool
    assert all(env.T[i] == 17 and env.cmd_vx[i] == 1.0 for i in np.flatnonzero(env.gait == trot))
    others = np.flatnonzero(env.gait != trot)
    assert len({int(env.T[i]) for i in others}) > 3  # fresh draws: their periods vary
    env.mix_in({"TROT": [hard]}, 0.0)  # share 0: fresh draws again
    env.reset(np.arange(env.N))
    assert {int(env.T[i]) for i in np.flatnonzero(env.gait == trot)} != {17}
    with pytest.raises(ValueError, match="no family HOP"):
        env.mix_in({"HOP": [hard]}, 0.5)
    with pytest.raises(ValueError, match="share must be in"):
        env.mix_in({"TROT": [hard]}, 1.5)
