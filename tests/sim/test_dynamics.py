"""Dynamics variants: what ``apply`` writes into the model, seeded pushes, latency, randomization."""

import copy
from dataclasses import replace

import numpy as np
import pytest

from saytap_eval.sim import dynamics as dyn

mujoco = pytest.importorskip("mujoco")

from saytap_eval.sim.config import eval_config, wide_config  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy  # noqa: E402
from saytap_eval.sim.env import A1Env  # noqa: E402
from saytap_eval.sim.mjcf import TORQUE_LIMIT  # noqa: E402
from saytap_eval.sim.model import load_model  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402
from saytap_eval.sim.rollout import policy_eval_config  # noqa: E402


def applied(name_or_dyn):
    d = dyn.get_preset(name_or_dyn) if isinstance(name_or_dyn, str) else name_or_dyn
    return dyn.apply(copy.copy(load_model()), d, 20.0, 0.5, TORQUE_LIMIT)


def test_presets_write_their_fields():
    base = load_model()
    assert np.allclose(applied("damped").dof_damping[6:], [1, 2, 2] * 4) and (base.dof_damping == 0).all()
    assert np.allclose(applied("slippery").geom_friction[:, 0], 0.4)
    trunk = base.body("trunk").id
    assert applied("payload").body_mass[trunk] == pytest.approx(base.body_mass[trunk] + 2.0)
    nominal = applied("nominal")
    for f in ("dof_damping", "geom_friction", "body_mass", "actuator_gainprm", "actuator_biasprm"):
        assert np.allclose(getattr(nominal, f), getattr(base, f)), f


def test_motor_strength_scales_gains_and_torque_limit():
    m = applied(dyn.Dynamics("weak", motor_strength=0.9))
    assert np.allclose(m.actuator_gainprm[:, 0], 18.0) and np.allclose(m.actuator_biasprm[:, 1:3], [-18.0, -0.45])
    assert np.allclose(m.actuator_forcerange[:, 1], 0.9 * TORQUE_LIMIT)


def test_unknown_preset_lists_the_names():
    with pytest.raises(KeyError, match="nominal, damped, slippery, payload, push, menagerie"):
        dyn.get_preset("icy")


def test_pushes_are_seeded_and_within_range():
    def schedule(seed):
        p = dyn.Pushes((2.0, 3.0), (0.5, 1.0), 0.02)
        p.reset(np.arange(3), [np.random.default_rng([seed, i]) for i in range(3)])
        return np.stack([p.kicks(np.ones(3, bool)) for _ in range(500)])

    a, b = schedule(1), schedule(1)
    assert (a == b).all() and not (a == schedule(2)).all()
    speeds = np.linalg.norm(a, axis=2)
    kicked = speeds[speeds > 0]
    assert kicked.min() >= 0.5 and kicked.max() <= 1.0
    gaps = np.diff(np.flatnonzero(speeds[:, 0] > 0)) * 0.02
    assert len(gaps) >= 2 and gaps.min() >= 2.0 - 0.021 and gaps.max() <= 3.0 + 0.021


def test_push_preset_kicks_the_base_and_changes_the_rollout():
    t = build("STAND_STILL", 20, 1.0, 0.0)
    policy = MLPPolicy()  # zero actions would let the robot sink (kp 20) and reset before any push
    cfg = policy_eval_config(policy, 1)  # the default controller's own observation (look-ahead, history)
    pushed = A1Env(cfg, fixed_templates=[t], dynamics=dyn.get_preset("push"))
    calm = A1Env(cfg, fixed_templates=[t])
    seen, kicks = [], pushed.pushes.kicks

    def spy(enabled):
        k = kicks(enabled)
        seen.append(np.linalg.norm(k[0]))
        return k

    pushed.pushes.kicks = spy
    obs_p, obs_c = pushed.observe()[0], calm.observe()[0]
    for _ in range(150):
        obs_p = pushed.step(policy.act(obs_p))[0]
        obs_c = calm.step(policy.act(obs_c))[0]
    seen = np.array(seen)
    assert 1 <= (seen > 0).sum() <= 2 and seen[seen > 0].min() >= 0.5
    assert not np.allclose(pushed.state[0, 1:4], calm.state[0, 1:4], atol=1e-3)


def test_one_step_latency_delays_the_action_by_one_control_step():
    t = build("TROT", 20, 0.5, 0.0)
    rng = np.random.default_rng(0)
    acts = rng.normal(0, 0.5, (20, 1, 12))
    late = A1Env(eval_config(1), fixed_templates=[t], dynamics=dyn.Dynamics("late", latency_substeps=4))
    now = A1Env(eval_config(1), fixed_templates=[t])
    for k in range(20):
        late.step(acts[k])
        now.step(acts[k - 1] if k else np.zeros((1, 12)))
    qpos = slice(1, 1 + now.nq)
    assert np.allclose(late.state[0, qpos], now.state[0, qpos], atol=1e-8)


def test_randomized_bank_covers_the_issue_ranges_and_is_seeded():
    cfg = replace(wide_config(), num_envs=8)
    a, b = A1Env(cfg), A1Env(cfg)
    damp = np.array([m.dof_damping[7] for m in a._gain_models])
    fric = np.array([m.geom_friction[0, 0] for m in a._gain_models])
    assert damp.min() == 0.0 and damp.max() > 1.5 and fric.min() < 0.5 and fric.max() > 1.0
    assert all(np.allclose(x.dof_damping, y.dof_damping) for x, y in zip(a._gain_models, b._gain_models))
    assert {v.latency_substeps for v in a._variants} >= {0, 4}


def test_friction_power_one_draws_the_uniform_numbers_and_two_draws_lower_floors():
    """Power 1 is numpy's own uniform draw (the banks of earlier runs, digit for digit); power 2 puts
    a third of the floors at or below the slippery preset's 0.4, against a tenth."""
    uniform, low = dyn.Randomization(), dyn.Randomization(friction_power=2.0)
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    got = [dyn.draw(a, uniform) for _ in range(5)]
    for g in got:  # the same rng calls in the same order: damping, friction, payload, ...
        b.uniform()
        assert g.friction == b.uniform(*uniform.friction)
        b.uniform(size=4), b.uniform(), b.integers(0, 5)
    rng = np.random.default_rng(0)
    f1 = np.array([dyn.draw(rng, uniform).friction for _ in range(2000)])
    f2 = np.array([dyn.draw(rng, low).friction for _ in range(2000)])
    assert f1.min() >= 0.3 and f2.min() >= 0.3 and f1.max() <= 1.25 and f2.max() <= 1.25
    assert 0.07 < (f1 <= 0.4).mean() < 0.14 and 0.28 < (f2 <= 0.4).mean() < 0.36


@pytest.mark.parametrize("field, value, says", [
    ("bank", 0, "bank is a number of models"),
    ("damping", (1.0, 0.5), "damping is a range"),
    ("friction", (0.0, 1.0), "friction is a range"),
    ("push_interval_s", (0.0, 2.0), "push_interval_s is a range"),
    ("friction_power", 0.0, "friction_power must be positive"),
    ("friction_power", 11.0, "friction_power must be positive"),
    ("damping_power", -1.0, "damping_power must be positive"),
    ("max_latency_substeps", 1.5, "max_latency_substeps is a whole number"),
    ("nominal_share", 1.2, "nominal_share is a share"),
])
def test_a_randomization_that_cannot_be_drawn_is_refused(field, value, says):
    """A bad field is refused where it is made, for every caller (a stored config, Python), not
    only by the CLI's checks."""
    from dataclasses import replace

    with pytest.raises(ValueError, match=says):
        replace(dyn.Randomization(), **{field: value})
    assert replace(dyn.Randomization(), payload_kg=[-2.0, -1.0]).payload_kg == [-2.0, -1.0]  # a JSON list, negative
