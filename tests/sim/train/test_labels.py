"""Teacher labels (issue 20): what a worker keeps around falls, and the teacher it builds."""

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("mujoco")
pytest.importorskip("proxsuite")

from saytap_eval.sim.train import labels as L  # noqa: E402


@pytest.fixture
def robot_0_falls_at_step_10(monkeypatch):
    """``A1Env.step`` reports robot 0 fallen at its 10th step and nobody else ever."""
    from saytap_eval.sim.env import A1Env

    step = A1Env.step

    def falls_at_step_10(self, actions):
        out = step(self, actions)
        self._n = getattr(self, "_n", 0) + 1
        out[4]["fell"] = np.zeros(self.N, bool)
        if self._n == 10:
            out[4]["fell"][0] = True
        return out

    monkeypatch.setattr(A1Env, "step", falls_at_step_10)


def test_the_states_before_a_fall_are_dropped(robot_0_falls_at_step_10, tiny_distill):
    """A robot that falls at once leaves no labels from its last DROP_BEFORE_FALL steps."""
    cfg = tiny_distill()
    got = L.collect(replace(cfg.sim, num_envs=2), 0, 40, 1.0, None, cfg.hidden)  # 20 steps of 2 robots
    assert got["dropped"] == 10 and len(got["obs"]) == 30  # robot 0's steps 0..9 (fewer than 25 existed)


def test_drop_before_fall_0_keeps_every_label(robot_0_falls_at_step_10, tiny_distill):
    cfg = tiny_distill(drop_before_fall=0)
    got = L.collect(replace(cfg.sim, num_envs=2), 0, 40, 1.0, None, cfg.hidden, drop_before_fall=cfg.drop_before_fall)
    assert got["dropped"] == 0 and len(got["obs"]) == 40
    with pytest.raises(ValueError, match="drop_before_fall"):
        tiny_distill(drop_before_fall=-1)


def test_the_labels_of_robots_the_teacher_abstains_on_are_dropped(monkeypatch, tiny_distill):
    """Screen ``"drop"``: every label of a robot marked by ``MPCTeacher.abstaining`` is dropped."""
    from saytap_eval.sim.train.teacher import MPCTeacher

    monkeypatch.setattr(MPCTeacher, "abstaining", property(lambda self: np.array([True, False])))
    cfg = tiny_distill(drop_before_fall=0)
    got = L.collect(replace(cfg.sim, num_envs=2), 0, 40, 1.0, None, cfg.hidden, drop_before_fall=0)
    assert got["dropped"] == 20 and len(got["obs"]) == 20  # robot 0's 20 steps


def test_teacher_mu_is_the_teachers_friction_on_every_floor(monkeypatch, tiny_distill):
    """``teacher_mu`` replaces the true friction (randomized, unseen by the student) in every robot's MPC."""
    from saytap_eval.sim.train.teacher import MPCTeacher

    bound = []
    bind = MPCTeacher.bind
    monkeypatch.setattr(MPCTeacher, "bind", lambda self, env: (bound.append(self), bind(self, env))[1])
    cfg = tiny_distill()
    for mu in (None, 0.3):
        L.collect(replace(cfg.sim, num_envs=3), 0, 6, 1.0, None, cfg.hidden, replace(cfg.teacher, mu=mu))
    (true, fixed) = ({c.p.srb.mu for c in t._ctrl} for t in bound)
    assert fixed == {0.3} and 0.3 not in true and len(true) > 1  # the bank's frictions differ by robot
    with pytest.raises(ValueError, match="teacher_mu"):
        tiny_distill(teacher_mu=0.0)


def test_the_latency_aware_teacher_reaches_the_collection(monkeypatch, tiny_distill):
    from saytap_eval.sim.train.teacher import MPCTeacher

    bound = []
    bind = MPCTeacher.bind
    monkeypatch.setattr(MPCTeacher, "bind", lambda self, env: (bound.append(self), bind(self, env))[1])
    cfg = tiny_distill(teacher_latency="robot")
    for latency in (0, cfg.teacher_latency, 2):
        got = L.collect(replace(cfg.sim, num_envs=2), 0, 4, 1.0, None, cfg.hidden,
                        replace(cfg.teacher, latency=latency))
        assert len(got["obs"]) == 4 and np.isfinite(got["act"]).all()
    assert [t.latency for t in bound] == [0, "robot", 2]
    for bad in (5, -1, "mean", True):
        with pytest.raises(ValueError, match="latency"):
            tiny_distill(teacher_latency=bad)


def test_teacher_set_changes_the_teachers_params(monkeypatch, tiny_distill):
    """``teacher_set`` reaches every robot's MPC through ``DistillConfig.teacher`` (no settings: the
    reference's params, position held on stands only); a field MPCParams lacks is refused at configuration."""
    from saytap_eval.sim.train.teacher import MPCTeacher

    bound = []
    bind = MPCTeacher.bind
    monkeypatch.setattr(MPCTeacher, "bind", lambda self, env: (bound.append(self), bind(self, env))[1])
    cfg = tiny_distill(teacher_set=(("narrow_long", 0.95), ("srb.horizon", 12)))
    L.collect(replace(cfg.sim, num_envs=2), 0, 4, 1.0, None, cfg.hidden, cfg.teacher)
    L.collect(replace(cfg.sim, num_envs=2), 0, 4, 1.0, None, cfg.hidden)
    (changed, plain) = ({(c.p.narrow_long, c.p.srb.horizon, c.p.hold_position) for c in t._ctrl} for t in bound)
    assert changed == {(0.95, 12, "standing")} and plain == {(0.95, 16, "standing")}
    for bad, says in (((("narow_long", 0.9),), "no field 'narow_long'"), ((("narrow_long", "x"),), "takes a float")):
        with pytest.raises(ValueError, match=says):
            tiny_distill(teacher_set=bad)


def _write_round(out, r, n):
    (out / "data").mkdir(parents=True, exist_ok=True)
    np.savez(out / "data" / f"round_{r}.npz", obs=np.full((n, 3), r, np.float32), act=np.full((n, 2), r, np.float32),
             beta=0.0)


def test_read_labels_returns_one_array_per_round_in_order(tmp_path):
    for r, n in enumerate((2, 3)):
        _write_round(tmp_path, r, n)
    obs, act = L.read_labels(tmp_path)
    assert [len(o) for o in obs] == [2, 3]
    assert [float(a[0, 0]) for a in act] == [0.0, 1.0]
    obs, _ = L.read_labels(tmp_path, 1)  # what a resume after round 0 reads
    assert len(obs) == 1


def test_read_labels_names_the_missing_rounds(tmp_path):
    """A checkpoint without its labels (a new machine: data/ is not committed) is a usage error."""
    from saytap_eval.errors import UsageError

    _write_round(tmp_path, 1, 2)
    with pytest.raises(UsageError, match=r"round_0\.npz are missing.*new --out"):
        L.read_labels(tmp_path, 2)
    with pytest.raises(UsageError, match=r"round_0\.npz"):
        L.read_labels(tmp_path)  # one file found, but it is round 1's
