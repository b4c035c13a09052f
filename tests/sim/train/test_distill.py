"""Distillation (issue 20): rounds, the student file, resume and refusals, on a tiny run.

The run is tiny (one worker, 4 robots, 32 labels a round): it checks the machinery, not the
student's quality (the card measures that).
"""

import json
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("mujoco")
pytest.importorskip("proxsuite")

from saytap_eval.errors import UsageError  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy  # noqa: E402
from saytap_eval.sim.train import distill as D  # noqa: E402

TINY = dict(eval_seconds=0.2, eval_per_family=1, torch_threads=1, say=lambda m: None)


def tiny(**kw) -> D.DistillConfig:
    base = D.DistillConfig(sim=replace(D.default_config().sim, num_envs=4), betas=(1.0, 0.5), labels_per_round=32,
                           workers=1, epochs=1, batch_size=16, hidden=(32, 16))
    return replace(base, **kw)


def test_rounds_write_data_progress_and_a_loadable_student(tmp_path):
    rows = D.distill(tmp_path, tiny(), **TINY)
    assert [r["round"] for r in rows] == [0, 1]
    # the data set aggregates (DAgger): 32 states a round, less the 0.5 s before each fall
    assert rows[0]["labels"] == 32 - rows[0]["dropped"]
    assert rows[1]["labels"] == rows[0]["labels"] + 32 - rows[1]["dropped"]
    assert (tmp_path / "data" / "round_1.npz").is_file() and (tmp_path / "rounds" / "policy_1.pt").is_file()
    d = np.load(tmp_path / "data" / "round_0.npz")
    n = rows[0]["labels"]
    assert d["obs"].shape == (n, 111) and d["act"].shape == (n, 12) and np.isfinite(d["act"]).all()
    student = MLPPolicy(tmp_path / "policy.pt")
    assert student.obs.look_ahead == 16 and student.obs.phase_input
    assert student.act(d["obs"][:3]).shape == (3, 12)
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["rounds"] == 2 and meta["labels"] == rows[1]["labels"]


def test_resume_continues_after_the_last_round(tmp_path):
    D.distill(tmp_path, tiny(), max_minutes=1e-9, **TINY)  # stops after round 0
    assert (tmp_path / "progress.csv").read_text().count("\n") == 2
    rows = D.distill(tmp_path, tiny(), resume=True, **TINY)
    assert [r["round"] for r in rows] == [1]


def test_resume_with_more_betas_adds_rounds(tmp_path):
    D.distill(tmp_path, tiny(betas=(1.0,)), **TINY)
    rows = D.distill(tmp_path, tiny(betas=(1.0, 0.0, 0.0)), resume=True, **TINY)
    assert [r["round"] for r in rows] == [1, 2]
    assert json.loads((tmp_path / D.CONFIG_FILE).read_text())["betas"] == [1.0, 0.0, 0.0]
    assert D.extends({"betas": [1.0], "epochs": 8}, {"betas": [1.0, 0.0], "epochs": 8})
    assert not D.extends({"betas": [1.0, 0.5], "epochs": 8}, {"betas": [1.0], "epochs": 8})


def test_a_folder_in_use_or_with_other_settings_is_refused(tmp_path):
    D.distill(tmp_path, tiny(betas=(1.0,)), **TINY)
    with pytest.raises(UsageError, match="holds a distillation"):
        D.distill(tmp_path, tiny(betas=(1.0,)), **TINY)
    with pytest.raises(UsageError, match="differs"):
        D.distill(tmp_path, tiny(betas=(1.0,), epochs=2), resume=True, **TINY)
    with pytest.raises(UsageError, match="differs"):  # a stored round's beta cannot change
        D.distill(tmp_path, tiny(betas=(0.5, 0.0)), resume=True, **TINY)
    (tmp_path / ".lock").write_text("1\n")  # pid 1 is alive and is not us
    with pytest.raises(UsageError, match="in use"):
        D.distill(tmp_path, tiny(betas=(1.0,)), resume=True, **TINY)


def test_bad_settings_are_value_errors():
    with pytest.raises(ValueError, match="betas"):
        tiny(betas=(1.5,))
    with pytest.raises(ValueError, match="labels_per_round"):
        tiny(labels_per_round=1)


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


def test_the_states_before_a_fall_are_dropped(robot_0_falls_at_step_10):
    """A robot that falls at once leaves no labels from its last DROP_BEFORE_FALL steps."""
    cfg = tiny()
    got = D.collect(replace(cfg.sim, num_envs=2), 0, 40, 1.0, None, cfg.hidden)  # 20 steps of 2 robots
    assert got["dropped"] == 10 and len(got["obs"]) == 30  # robot 0's steps 0..9 (fewer than 25 existed)


def test_a_history_student_starts_from_a_plain_one_and_acts_as_it_did(tmp_path, monkeypatch):
    """``init_from`` maps the columns the two observations share; the history starts at zero weight."""
    import torch

    from saytap_eval.sim.obs import PROPRIO

    D.distill(tmp_path / "plain", tiny(betas=(1.0,)), **TINY)
    plain = MLPPolicy(tmp_path / "plain" / "policy.pt")
    cfg = tiny(betas=(0.0,), epochs=0, init_from=str(tmp_path / "plain" / "policy.pt"),
               sim=replace(tiny().sim, obs_history=2))
    seen = []
    collect_round = D.collect_round

    def spy(cfg, r, student):
        seen.append(student is not None)
        return collect_round(cfg, r, student)

    monkeypatch.setattr(D, "collect_round", spy)
    rows = D.distill(tmp_path / "hist", cfg, **TINY)
    assert seen == [True] and rows[0]["labels"] > 0  # round 0 with beta 0: the warm student drove
    student = MLPPolicy(tmp_path / "hist" / "policy.pt")
    assert student.obs.obs_history == 2 and student.obs.dim == 111 + 84
    x = np.random.default_rng(0).normal(size=(6, 111)).astype(np.float32)
    past = np.random.default_rng(1).normal(size=(6, 84)).astype(np.float32)  # any past: zero weight
    np.testing.assert_allclose(student.act(np.concatenate([x, past], axis=1)), plain.act(x), atol=1e-5)
    d = np.load(tmp_path / "hist" / "data" / "round_0.npz")
    assert d["obs"].shape[1] == 195 and np.isfinite(d["obs"][:, 111:]).all()
    assert np.abs(d["obs"][:, 111:153] - d["obs"][:, list(PROPRIO)]).max() > 0  # the past is not the present
    with pytest.raises(UsageError, match="layers"):
        D.start_from(torch.nn.Linear(1, 1), tmp_path / "plain" / "policy.pt", student.obs, (64,))


def test_a_run_stored_before_an_option_existed_resumes_with_its_default():
    stored = D.plain_dict(tiny())
    del stored["init_from"], stored["sim"]["obs_history"]
    assert D.extends(stored, D.plain_dict(tiny(betas=(1.0, 0.5, 0.0))))
    assert not D.extends(stored, D.plain_dict(tiny(sim=replace(tiny().sim, obs_history=1))))


def test_drop_before_fall_0_keeps_every_label(robot_0_falls_at_step_10):
    cfg = tiny(drop_before_fall=0)
    got = D.collect(replace(cfg.sim, num_envs=2), 0, 40, 1.0, None, cfg.hidden, drop_before_fall=cfg.drop_before_fall)
    assert got["dropped"] == 0 and len(got["obs"]) == 40
    with pytest.raises(ValueError, match="drop_before_fall"):
        tiny(drop_before_fall=-1)


def test_data_from_joins_another_runs_labels_and_checks_their_width(tmp_path):
    """``data_from``: the other run's labels are in the first fit's data set; they are not copied."""
    D.distill(tmp_path / "a", tiny(betas=(1.0,)), **TINY)
    theirs = len(np.load(tmp_path / "a" / "data" / "round_0.npz")["obs"])
    rows = D.distill(tmp_path / "b", tiny(betas=(0.0,), drop_before_fall=0, data_from=str(tmp_path / "a"),
                                          init_from=str(tmp_path / "a" / "policy.pt")), **TINY)
    assert rows[0]["labels"] == theirs + 32  # drop_before_fall 0: all 32 of its own are kept
    assert len(np.load(tmp_path / "b" / "data" / "round_0.npz")["obs"]) == 32
    assert json.loads((tmp_path / "b" / "meta.json").read_text())["labels_borrowed"] == theirs
    with pytest.raises(UsageError, match="111 values, this run's 153"):
        D.distill(tmp_path / "c", tiny(data_from=str(tmp_path / "a"), sim=replace(tiny().sim, obs_history=1)), **TINY)
    assert not (tmp_path / "c").exists()  # refused before the folder was made
    with pytest.raises(UsageError, match="no data/round"):
        D.distill(tmp_path / "d", tiny(data_from=str(tmp_path / "b" / "rounds")), **TINY)


def test_teacher_mu_is_the_teachers_friction_on_every_floor(monkeypatch):
    """``teacher_mu`` replaces the true friction (randomized, unseen by the student) in every robot's MPC."""
    from saytap_eval.sim.train.teacher import MPCTeacher

    bound = []
    bind = MPCTeacher.bind
    monkeypatch.setattr(MPCTeacher, "bind", lambda self, env: (bound.append(self), bind(self, env))[1])
    cfg = tiny()
    for mu in (None, 0.3):
        D.collect(replace(cfg.sim, num_envs=3), 0, 6, 1.0, None, cfg.hidden, teacher_mu=mu)
    (true, fixed) = ({c.p.srb.mu for c in t._ctrl} for t in bound)
    assert fixed == {0.3} and 0.3 not in true and len(true) > 1  # the bank's frictions differ by robot
    with pytest.raises(ValueError, match="teacher_mu"):
        tiny(teacher_mu=0.0)
