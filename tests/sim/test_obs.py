"""Observation options (issue 9): the default is the paper's 65 values exactly; look-ahead and phase input."""

from dataclasses import replace

import numpy as np
import pytest

from saytap_eval.sim.obs import MAX_LOOK_AHEAD, PAPER, ObsOptions, column_map

mujoco = pytest.importorskip("mujoco")

from saytap_eval.language.template import Template  # noqa: E402
from saytap_eval.sim.a1 import DEFAULT_POSE, OBS_SCALES  # noqa: E402
from saytap_eval.sim.config import SimConfig, default_config, eval_config  # noqa: E402
from saytap_eval.sim.env import NOISE, A1Env, quat_rotate_inv  # noqa: E402


def paper_formula(env: A1Env) -> tuple[np.ndarray, np.ndarray]:
    """The paper's observation written out from the state (Sec. 3.2, App. C), independently of env.observe."""
    n, nq = env.N, env.nq
    qpos, qvel = env.state[:, 1:1 + nq], env.state[:, 1 + nq:1 + nq + env.nv]
    quat = qpos[:, 3:7]
    rows = []
    for i in range(n):
        window = [env.pattern[i, :, (env.phase[i] + k) % env.T[i]] for k in range(1, 6)]  # t+1..t+5, step-major
        rows.append(np.concatenate([qvel[i, 3:6] * 0.25,
                                    quat_rotate_inv(quat[i:i + 1], np.array([[0.0, 0.0, -1.0]]))[0],
                                    [env.cmd_vx[i] * 2.0, 0.0, 0.0], qpos[i, 7:] - np.array(DEFAULT_POSE),
                                    qvel[i, 6:] * 0.05, env.last_action[i], np.concatenate(window)]))
    obs = np.array(rows)
    v_base = quat_rotate_inv(quat, qvel[:, 0:3]) * OBS_SCALES["critic_lin_vel"]
    return obs, np.concatenate([obs, v_base], axis=1)


def test_default_observation_is_exactly_the_papers():
    cfg = default_config()
    assert (cfg.look_ahead, cfg.phase_input, cfg.rewards.foot_clearance) == (5, False, 0.0) and cfg.obs == PAPER
    env = A1Env(eval_config(num_envs=6, seed=2))
    rng = np.random.default_rng(1)
    for _ in range(7):
        env.step(rng.normal(0, 0.5, (6, 12)))
    obs, critic = env.observe()
    want, want_critic = paper_formula(env)
    assert obs.shape == (6, 65) and critic.shape == (6, 68)
    np.testing.assert_array_equal(obs, want.astype(np.float32))
    np.testing.assert_array_equal(critic, want_critic.astype(np.float32))


def test_default_training_noise_keeps_its_shape_and_leaves_the_window_exact():
    env = A1Env(replace(default_config(), num_envs=5, seed=4, noise_level=1.0))
    obs, critic = env.observe()
    exact, _ = paper_formula(env)
    assert NOISE.shape == (65,) and (NOISE[45:] == 0).all()
    assert (np.abs(obs - exact) <= NOISE + 1e-5).all()
    np.testing.assert_array_equal(obs[:, 45:], exact[:, 45:].astype(np.float32))
    np.testing.assert_array_equal(critic[:, :65], exact.astype(np.float32))  # the critic sees no noise


@pytest.mark.parametrize("look_ahead,phase", [(1, False), (5, True), (8, False), (8, True), (25, True)])
def test_observation_widths_follow_the_options(look_ahead, phase):
    env = A1Env(replace(default_config(), num_envs=3, look_ahead=look_ahead, phase_input=phase, noise_level=1.0))
    obs, critic = env.observe()
    width = 45 + 4 * look_ahead + (2 if phase else 0)
    assert obs.shape == (3, width) and critic.shape == (3, width + 3) and env._noise.shape == (width,)
    assert (env._noise[45:] == 0).all()
    np.testing.assert_array_equal(obs[:, 45:45 + 4 * look_ahead], env.desired_window().reshape(3, -1))
    assert ObsOptions.from_width(width) == ObsOptions(look_ahead, phase)
    assert ObsOptions.from_width(width + 3, critic=True) == ObsOptions(look_ahead, phase)


def test_every_width_names_one_layout():
    seen = {}
    for la in range(1, MAX_LOOK_AHEAD + 1):
        for phase in (False, True):
            o = ObsOptions(la, phase)
            assert o.dim not in seen and ObsOptions.from_width(o.dim) == o and len(o.names()) == o.dim
            seen[o.dim] = o
    for bad in (44, 45, 46, 47, 64, 66, 200):
        with pytest.raises(ValueError):
            ObsOptions.from_width(bad)


def test_a_longer_window_follows_the_template_cyclically():
    rows = ["1000000", "0100000", "0010000", "0001000"]  # FL, FR, RL, RR each down at its own step, T = 7
    t = Template.from_rows(rows, 0.0)
    env = A1Env(replace(eval_config(num_envs=1), look_ahead=12), fixed_templates=[t])
    env.phase[:] = 5
    w = env.desired_window()[0]  # (12 steps, 4 feet) in Menagerie order FR, FL, RR, RL
    steps = [(5 + k) % 7 for k in range(1, 13)]
    saytap = np.array([[int(r[s]) for r in rows] for s in steps])  # (12, 4) in SayTap order
    np.testing.assert_array_equal(w, saytap[:, [1, 0, 3, 2]])


def test_phase_features_on_a_hand_made_state():
    t = Template(np.ones((4, 20), dtype=np.uint8), 0.0)
    env = A1Env(replace(eval_config(num_envs=3), phase_input=True), fixed_templates=[t] * 3)
    env.T[:] = [20, 20, 8]
    env.phase[:] = [0, 5, 10]  # cycle positions 0, 1/4 and 2/8
    f = env.phase_features()
    np.testing.assert_allclose(f, [[0, 1], [1, 0], [1, 0]], atol=1e-12)
    obs, critic = env.observe()
    np.testing.assert_allclose(obs[:, 65:67], f, atol=1e-7)  # after the 5-step window
    np.testing.assert_allclose(critic[:, 65:67], f, atol=1e-7)


def test_the_phase_starts_each_template_at_zero_and_advances_one_column_a_step():
    t = Template.from_rows(["1100"] * 4, 0.0)
    env = A1Env(replace(eval_config(num_envs=1), phase_input=True), fixed_templates=[t])
    seen = []
    for _ in range(5):
        seen.append(env.observe()[0][0, 65:67])
        env.step(np.zeros((1, 12)))
    angles = np.arctan2([s[0] for s in seen], [s[1] for s in seen]) % (2 * np.pi)
    np.testing.assert_allclose(angles, [0, np.pi / 2, np.pi, 3 * np.pi / 2, 0], atol=1e-6)


@pytest.mark.parametrize("kw", [{"look_ahead": 0}, {"look_ahead": 26}, {"look_ahead": 2.5}, {"look_ahead": True},
                                {"phase_input": "yes"}, {"clearance_height": 0.0}, {"clearance_height": 1.0}])
def test_bad_options_are_refused(kw):
    with pytest.raises(ValueError):
        SimConfig(**kw)


def test_options_from_a_policy_config_default_to_the_papers():
    assert ObsOptions.from_config({}) == PAPER and ObsOptions.from_config(None) == PAPER
    assert ObsOptions.from_config({"look_ahead": 8, "phase_input": True, "seed": 3}) == ObsOptions(8, True)
    assert ObsOptions.from_config(SimConfig(look_ahead=3)) == ObsOptions(3, False)
    with pytest.raises(TypeError):
        ObsOptions.from_config("look_ahead=8")


def test_column_map_matches_entries_by_meaning():
    cols = column_map(PAPER, ObsOptions(8, True))
    assert cols[:65].tolist() == list(range(65)) and (cols[65:] == -1).all() and len(cols) == 79
    back = column_map(ObsOptions(8, True), PAPER, critic=True)
    assert back.tolist() == list(range(65)) + [79, 80, 81]  # the critic's linear velocity follows the phase


def test_a_history_appends_past_proprioception_most_recent_first():
    from saytap_eval.sim.obs import PROPRIO

    opts = ObsOptions(16, True, False, 3)
    assert opts.dim == 111 + 3 * 42 and opts.layout()["history"] == (111, 126)
    assert opts.names()[111] == "ang_vel[0]@t-1" and opts.names()[-1] == "last_action[11]@t-3"
    assert "command[0]@t-1" not in opts.names()  # the command is constant within an episode
    assert ObsOptions.from_config({"look_ahead": 16, "phase_input": True, "obs_history": 3}) == opts
    assert opts.as_dict()["obs_history"] == 3 and "obs_history" not in PAPER.as_dict()
    env = A1Env(replace(eval_config(num_envs=3, seed=1), look_ahead=16, phase_input=True, obs_history=3,
                        noise_level=0.05))
    seen = [env.observe()[0]]
    for _ in range(4):
        seen.append(env.step(np.full((3, 12), 0.3))[0])
    first = seen[0][:, PROPRIO]
    np.testing.assert_array_equal(seen[0][:, 111:], np.tile(first, 3))  # no past yet: the first values repeat
    for k in range(1, 5):  # the past is what the robot was shown (noise included), not a new draw
        for lag in (1, 2, 3):
            want = seen[max(0, k - lag)][:, PROPRIO]
            np.testing.assert_array_equal(seen[k][:, 111 + 42 * (lag - 1):111 + 42 * lag], want)
    env.reset(np.array([1]))
    again = env.observe()[0]
    np.testing.assert_array_equal(again[1, 111:], np.tile(again[1, PROPRIO], 3))  # a new episode forgets
    np.testing.assert_array_equal(again[0, 111:153], seen[3][0, PROPRIO])  # observing again is no step


def test_a_history_is_never_read_from_a_width_and_bad_lengths_are_refused():
    assert ObsOptions.from_width(ObsOptions(16, True).dim).obs_history == 0
    for bad in (-1, 9, 1.5, True):
        with pytest.raises(ValueError, match="obs_history"):
            ObsOptions(obs_history=bad)
