"""The MPC teacher (issue 20): its targets in the student's action space, on one simulated robot."""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("proxsuite")

from saytap_eval.language.template import Template  # noqa: E402
from saytap_eval.sim.config import eval_config  # noqa: E402
from saytap_eval.sim.dynamics import Dynamics  # noqa: E402
from saytap_eval.sim.env import A1Env  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402
from saytap_eval.sim.rollout import simulate  # noqa: E402
from saytap_eval.sim.train.teacher import MPCTeacher, env_template  # noqa: E402


def test_env_template_round_trips_the_foot_order():
    # every foot different: a swapped row would show
    t = Template.from_rows(["1100110000", "1111100000", "1000000000", "1110001110"], velocity=0.3)
    env = A1Env(eval_config(num_envs=1), fixed_templates=[t])
    back = env_template(env, 0)
    assert back.rows() == t.rows() and back.velocity == pytest.approx(0.3)


def test_act_before_bind_is_an_error():
    with pytest.raises(RuntimeError, match="bind"):
        MPCTeacher().act(np.zeros((1, 65), np.float32))


def test_the_held_teacher_trots_through_the_policy_loop():
    """The teacher acts through A1Env.step like a student (one target per control step)."""
    trot = build("TROT", 20, 0.5, velocity=0.5)
    teacher = MPCTeacher()
    [res] = simulate([trot], teacher, seconds=3.0, seed=0)
    assert not res.fell and teacher.failures == 0
    assert res.contact_agreement >= 0.9
    assert abs(res.mean_vx - 0.5) <= 0.15


def test_the_teacher_is_rebuilt_for_each_template_and_deterministic():
    temps = [build("TROT", 20, 0.5, velocity=0.3), build("PACE", 24, 0.5, velocity=0.2)]
    a = [r.contact_agreement for r in simulate(temps, MPCTeacher(), seconds=1.0, seed=3)]
    b = [r.contact_agreement for r in simulate(temps, MPCTeacher(), seconds=1.0, seed=3)]
    assert a == b


def test_a_latency_aware_teacher_solves_ahead_and_only_where_there_is_latency():
    def robots(latency: int) -> A1Env:
        """Two robots whose actuation latency is ``latency`` substeps, after three steps at rest."""
        env = A1Env(eval_config(num_envs=2), dynamics=Dynamics(f"latency {latency}", latency_substeps=latency))
        for _ in range(3):
            env.step(np.zeros((2, 12)))  # the default pose throughout: the latency changes nothing yet
        env.prev_targets = env.default + 0.2  # a held target far from the pose: its effect shows
        return env

    def fresh_targets(latency: int, teacher_latency) -> np.ndarray:
        env = robots(latency)
        t = MPCTeacher(latency=teacher_latency)
        t.bind(env)
        out = t.targets()
        np.testing.assert_allclose(env.state, robots(latency).state, rtol=0, atol=1e-9)  # it predicts on its own copy
        return out

    same = dict(rtol=0, atol=1e-9)  # robots of two environments: their models and solves differ in rounding only
    np.testing.assert_allclose(robots(2).state, robots(0).state, **same)
    assert robots(2).latency.tolist() == [2, 2]
    at_rest = fresh_targets(0, 0)
    np.testing.assert_allclose(fresh_targets(0, "robot"), at_rest, **same)  # nothing to predict
    np.testing.assert_allclose(fresh_targets(2, 0), at_rest, **same)  # latency 0: the robot's own is unseen
    ahead = fresh_targets(2, "robot")
    assert np.isfinite(ahead).all() and np.abs(ahead - at_rest).max() > 1e-3
    # a fixed latency replaces each robot's own: the labels no longer depend on it
    np.testing.assert_allclose(fresh_targets(0, 2), ahead, **same)
    np.testing.assert_allclose(fresh_targets(3, 0), at_rest, **same)
    for bad in (5, "own", None):
        with pytest.raises(ValueError, match="latency"):
            MPCTeacher(latency=bad)


def test_a_fitted_target_is_the_mean_of_the_four_the_reference_sets_over_the_step(monkeypatch):
    """``fit``: from the same state, the reference's own step (``MPCController.step``, a servo target
    per physics step) sets four targets; the fitted label is their mean, and it leaves the robot as it was."""
    import mujoco

    from saytap_eval.sim.controllers.mpc.controller import MPCController

    env = A1Env(eval_config(num_envs=1), fixed_templates=[build("BOUND", 26, 0.5, velocity=0.5)])
    held = MPCTeacher()
    held.bind(env)
    obs, _ = env.observe()
    for _ in range(12):  # into the bound: a state where the torques change within a step
        obs, *_ = env.step(held.act(obs))
    before = env.state.copy()
    fit = MPCTeacher(fit=True)
    fit.bind(env)
    label = fit.targets()[0]
    np.testing.assert_array_equal(env.state, before)  # it steps its own copy
    m, d = env.models[0], mujoco.MjData(env.models[0])
    mujoco.mj_setState(m, d, env.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ref = MPCController(m, env_template(env, 0), fit.params)
    ref.reset(d)
    seen, step2 = [], mujoco.mj_step2
    monkeypatch.setattr(mujoco, "mj_step2", lambda m_, d_: (seen.append(d_.ctrl.copy()), step2(m_, d_)))
    ref.step(d, int(env.phase[0]))
    assert len(seen) == 4
    np.testing.assert_allclose(label, np.mean(seen, axis=0), rtol=0, atol=1e-6)
    assert np.ptp(np.array(seen), axis=0).max() > 1e-3  # the reference's four differ: a fit, not a copy
    assert fit.failures == 0


def test_a_declining_teacher_labels_what_it_cannot_walk_standing_still():
    """Screen ``"stand"``: a pronk from rest at -1 m/s (3 stance, 7 flight columns: the reference falls on
    it at its first landing) is labelled as a stand; a trot it walks is labelled as given."""
    pronk = Template.from_rows(["11100000001111111111"] * 4, velocity=-1.0)
    trot = build("TROT", 20, 0.5, velocity=0.3)
    env = A1Env(eval_config(num_envs=3), fixed_templates=[pronk, trot, pronk])
    teacher = MPCTeacher(screen="stand", screen_s=1.0)
    teacher.bind(env)
    obs, _ = env.observe()
    env.step(teacher.act(obs))
    assert teacher._declined.tolist() == [True, False, True]
    assert (teacher.screened, teacher.declined) == (3, 2)
    assert len(teacher._verdicts) == 2  # the same pronk twice: walked once
    stand, given = teacher._ctrl[0].sched.pattern, teacher._ctrl[1].sched.pattern
    assert stand.all() and teacher._ctrl[0].sched.velocity == 0.0
    assert not given.all()
    plain = MPCTeacher()
    plain.bind(env)
    assert plain.screened == 0 and not plain._declined.any()
    with pytest.raises(ValueError, match="screen_s must be 0..600 s"):
        MPCTeacher(screen="stand", screen_s=-1.0)
    with pytest.raises(ValueError, match="screen must be one of off, stand, drop"):
        MPCTeacher(screen="abstain", screen_s=1.0)


def test_an_abstaining_teacher_labels_as_given_and_marks_what_it_cannot_walk():
    """Screen ``"drop"``: the same walk; the pronk it falls on is walked as given (not a stand) and its
    robots are marked, so that the collection drops their labels."""
    pronk = Template.from_rows(["11100000001111111111"] * 4, velocity=-1.0)
    trot = build("TROT", 20, 0.5, velocity=0.3)
    env = A1Env(eval_config(num_envs=2), fixed_templates=[pronk, trot])
    teacher = MPCTeacher(screen="drop", screen_s=1.0)
    teacher.bind(env)
    obs, _ = env.observe()
    env.step(teacher.act(obs))
    assert teacher.abstaining.tolist() == [True, False] and teacher.declined == 1
    assert not teacher._ctrl[0].sched.pattern.all() and teacher._ctrl[0].sched.velocity == -1.0
    declining = MPCTeacher(screen="stand", screen_s=1.0)
    declining.bind(env)
    declining.act(env.observe()[0])
    assert not declining.abstaining.any()  # it stands instead; nothing is dropped
    for screen, seconds in (("drop", 0.0), ("off", 1.0)):  # a screen needs its walk, and only a screen has one
        with pytest.raises(ValueError, match="only a screen does"):
            MPCTeacher(screen=screen, screen_s=seconds)
