"""The MPC teacher (issue 20): its targets in the student's action space, on one simulated robot."""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("proxsuite")

from saytap_eval.language.template import Template  # noqa: E402
from saytap_eval.sim.config import eval_config  # noqa: E402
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
    env = A1Env(eval_config(num_envs=2))
    for _ in range(3):
        env.step(np.zeros((2, 12)))
    env.prev_targets = env.default + 0.2  # a held target far from the pose: its effect shows
    state = env.state.copy()

    def fresh_targets(latency: int, aware: bool, assumed: int | None = None) -> np.ndarray:
        env._latency = np.full_like(env._latency, latency)
        t = MPCTeacher(latency_aware=aware, assumed_latency=assumed)
        t.bind(env)
        return t.targets()

    np.testing.assert_array_equal(fresh_targets(0, True), fresh_targets(0, False))  # nothing to predict
    np.testing.assert_array_equal(fresh_targets(2, False), fresh_targets(0, False))  # unaware: latency unseen
    ahead = fresh_targets(2, True)
    assert env.latency.tolist() == [2, 2]
    assert np.isfinite(ahead).all() and np.abs(ahead - fresh_targets(0, False)).max() > 1e-3
    np.testing.assert_array_equal(env.state, state)  # it predicts on its own copy, never the environment's
    # an assumed latency replaces each robot's own: the labels no longer depend on it
    np.testing.assert_array_equal(fresh_targets(0, True, assumed=2), ahead)
    np.testing.assert_array_equal(fresh_targets(3, True, assumed=0), fresh_targets(0, False))
    with pytest.raises(ValueError, match="assumed_latency"):
        MPCTeacher(assumed_latency=2)  # without latency_aware it would be ignored: refused
