"""The optional privileged critic (privileged.py): off, nothing changes; on, 16 more critic columns that hold
each robot's dynamics parameters, realized contacts and foot heights."""

from dataclasses import replace

import numpy as np
import pytest

from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim.config import SimConfig, eval_config, wide_config
from saytap_eval.sim.obs import PAPER, PRIVILEGED, ObsOptions

pytest.importorskip("mujoco")

from saytap_eval.sim.a1 import TORQUE_LIMIT  # noqa: E402
from saytap_eval.sim.env import A1Env  # noqa: E402
from saytap_eval.sim.kinematics import FootKinematics  # noqa: E402
from saytap_eval.sim.privileged import HEIGHT_SCALE  # noqa: E402

SMALL_BANK = replace(dyn.Randomization(), bank=6, nominal_share=0.5)  # 3 nominal models, 3 random ones


def small(privileged: bool, **kw) -> SimConfig:
    return replace(wide_config(), num_envs=8, nthread=1, seed=5, randomization=SMALL_BANK, privileged_critic=privileged,
                   **kw)


def col(name: str) -> int:
    return PAPER.critic_dim + PRIVILEGED.index(name)


def test_the_option_is_off_by_default_and_only_ever_appends_critic_columns():
    assert not SimConfig().privileged_critic and SimConfig().obs == PAPER
    runs = []
    for privileged in (False, True):
        env, rng, out = A1Env(small(privileged)), np.random.default_rng(0), []
        for _ in range(12):
            out.append(env.step(rng.normal(0, 1, (8, 12))))
        runs.append((env, out))
    (plain_env, plain), (priv_env, priv) = runs
    for (o, c, r, d, i), (po, pc, pr, pd, pi) in zip(plain, priv):
        assert c.shape == (8, 68) and pc.shape == (8, 68 + len(PRIVILEGED)) == (8, 84)
        np.testing.assert_array_equal(po, o)  # noise included: the option draws no random numbers
        np.testing.assert_array_equal(pc[:, :68], c)
        np.testing.assert_array_equal(pr, r)
        np.testing.assert_array_equal(pd, d)
        assert i.keys() == pi.keys() and i["terms"].keys() == pi["terms"].keys()
    np.testing.assert_array_equal(priv_env.state, plain_env.state)


def test_the_columns_hold_each_robots_dynamics_contacts_and_foot_heights():
    env, rng = A1Env(small(True)), np.random.default_rng(1)
    for _ in range(15):
        env.step(rng.normal(0, 0.5, (8, 12)))
    _, critic = env.observe()
    extra = critic[:, PAPER.critic_dim:]
    assert extra.shape == (8, 16)
    np.testing.assert_array_equal(extra[:, 8:12], env.contact.astype(np.float32))
    assert 0 < env.contact.sum() < 32  # some feet up, some down: the check above means something
    qpos = env.state[:, 1:1 + env.nq]
    np.testing.assert_allclose(extra[:, 12:16], FootKinematics(env.model).sole_heights(qpos) * HEIGHT_SCALE,
                               rtol=1e-6, atol=1e-6)
    # the dynamics columns, read back from each robot's own MjModel and unscaled
    r, trunk = SMALL_BANK, env.model.body("trunk").id
    lo, hi = r.ranges().T
    raw = extra[:, :8] * (hi - lo) / 2 + (lo + hi) / 2
    for i in range(env.N):
        m, k = env.models[i], env.model_idx[i]
        assert m is env._gain_models[k]
        want = [m.dof_damping[7], m.geom_friction[:, 0].max(), m.body_mass[trunk] - env.model.body_mass[trunk],
                *(m.body_ipos[trunk] - env.model.body_ipos[trunk]), m.actuator_forcerange[0, 1] / TORQUE_LIMIT,
                env._latency[k]]
        np.testing.assert_allclose(raw[i], want, rtol=1e-5, atol=1e-6)
    nominal = env.model_idx < 3
    assert nominal.any() and not nominal.all()
    # builtin model: no passive damping, feet 0.8 (floor 0.6), no payload or shift, full strength, no latency
    np.testing.assert_allclose(extra[nominal, :8], np.tile(r.scale([0.0, 0.8, 0, 0, 0, 0, 1.0, 0]), (nominal.sum(), 1)),
                               rtol=1e-6)
    assert (np.abs(extra[~nominal, :8]) <= 1 + 1e-6).all()  # random draws lie in their ranges


def test_the_scaling_maps_each_range_to_minus_one_one():
    r = dyn.Randomization()
    lo, hi = r.ranges().T
    np.testing.assert_allclose(r.scale(lo), -1)
    np.testing.assert_allclose(r.scale(hi), 1)
    assert r.ranges().shape == (len(dyn.PARAMETERS), 2)
    assert replace(r, max_latency_substeps=0).scale(np.zeros(8))[7] == 0  # an empty range: 0, not nan


def test_an_evaluation_preset_is_what_the_columns_show():
    env = A1Env(replace(eval_config(2), privileged_critic=True), dynamics=dyn.get_preset("payload"))
    _, critic = env.observe()
    assert critic.shape == (2, 84)
    np.testing.assert_allclose(critic[:, col("dyn.payload_kg")], (2.0 - 1.0) / 2.0)  # +2 kg in -1..+3 kg


def test_options_names_and_widths():
    opts = ObsOptions(privileged_critic=True)
    assert opts.actor == PAPER and opts.dim == 65 and opts.critic_dim == 84 and not opts.is_paper
    names = opts.names(critic=True)
    assert len(names) == 84 and names[:68] == PAPER.names(critic=True) and tuple(names[68:]) == PRIVILEGED
    assert len(set(names)) == 84 and opts.names() == PAPER.names()
    assert ObsOptions.from_width(84, critic=True, privileged_critic=True) == opts
    assert ObsOptions.from_width(65, privileged_critic=True) == PAPER  # an actor's width knows no critic
    assert opts.as_dict() == {"look_ahead": 5, "phase_input": False, "privileged_critic": True}
    assert PAPER.as_dict() == {"look_ahead": 5, "phase_input": False} and "privileged critic" in opts.describe()
    assert ObsOptions.from_config({"privileged_critic": True}) == opts == SimConfig(privileged_critic=True).obs
    with pytest.raises(ValueError):
        SimConfig(privileged_critic="yes")
