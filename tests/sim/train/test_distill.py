"""Distillation (issue 20): rounds, the student file, resume and refusals, on a tiny run.

The run is tiny (one worker, 4 robots, 32 labels a round): it checks the machinery, not the
student's quality (the card measures that).
"""

import json
import shutil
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


def test_rounds_write_data_progress_and_a_loadable_student(tmp_path, tiny_distill):
    rows = D.distill(tmp_path, tiny_distill(), **TINY)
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


def test_resume_continues_after_the_last_round(tmp_path, tiny_distill):
    D.distill(tmp_path, tiny_distill(), max_minutes=1e-9, **TINY)  # stops after round 0
    assert (tmp_path / "progress.csv").read_text().count("\n") == 2
    rows = D.distill(tmp_path, tiny_distill(), resume=True, **TINY)
    assert [r["round"] for r in rows] == [1]


def test_resume_with_more_betas_adds_rounds(tmp_path, tiny_distill):
    D.distill(tmp_path, tiny_distill(betas=(1.0,)), **TINY)
    rows = D.distill(tmp_path, tiny_distill(betas=(1.0, 0.0, 0.0)), resume=True, **TINY)
    assert [r["round"] for r in rows] == [1, 2]
    assert json.loads((tmp_path / D.CONFIG_FILE).read_text())["betas"] == [1.0, 0.0, 0.0]
    run = {"betas": [1.0], "epochs": 8, "teacher_set": [["narrow_long", 0.95], ["max_flight", 0]], "teacher_fit": True}
    assert D.extends(run, {**run, "betas": [1.0, 0.0]})
    assert not D.extends({**run, "betas": [1.0, 0.5]}, run)


@pytest.mark.parametrize("old, latency", [
    ({"teacher_latency_aware": False, "teacher_assumed_latency": None}, 0),
    ({"teacher_latency_aware": True, "teacher_assumed_latency": None}, "robot"),
    ({"teacher_latency_aware": True, "teacher_assumed_latency": 2}, 2),
])
def test_a_run_stored_with_the_two_latency_fields_resumes_under_the_one(old, latency):
    """distill.json of 2026-12-20 (bench/students/dagger-keep-ppo-lat-d2) kept the teacher's latency in two fields."""
    now = D.plain_dict(D.DistillConfig(teacher_latency=latency))
    stored = {**{k: v for k, v in now.items() if k != "teacher_latency"}, **old}
    assert D.upgrade(stored)["teacher_latency"] == latency and "teacher_latency_aware" not in D.upgrade(stored)
    assert D.extends(stored, now)
    assert not D.extends(stored, D.plain_dict(D.DistillConfig(teacher_latency=1)))


def test_a_run_stored_before_teacher_set_had_the_references_params():
    """A distill.json without ``teacher_set`` (before 2026-12-21) resumes only under the reference's
    params of its day (narrow_long 0.85, flights uncut): the default (narrow_long 0.95, flights cut at
    8, today's reference's params) is another teacher."""
    now = D.plain_dict(D.DistillConfig())
    assert now["teacher_set"] == [["narrow_long", 0.95], ["max_flight", 8]]
    stored = {k: v for k, v in now.items() if k != "teacher_set"}
    assert D.upgrade(stored)["teacher_set"] == [["max_flight", 0], ["narrow_long", 0.85]]
    assert not D.extends(stored, now)
    assert D.extends(stored, D.plain_dict(D.DistillConfig(teacher_set=(("narrow_long", 0.85), ("max_flight", 0)))))
    assert not D.extends(stored, D.plain_dict(D.DistillConfig(teacher_set=())))  # today's reference: flights cut
    assert not D.extends(now, D.plain_dict(D.DistillConfig(teacher_set=(("narrow_long", 0.95), ("srb.horizon", 24)))))


def test_a_run_stored_before_teacher_fit_held_the_first_substeps_target():
    """A distill.json without ``teacher_fit`` (before 2026-12-21) resumes only with --no-teacher-fit:
    the default fits the target to the step, another teacher."""
    now = D.plain_dict(D.DistillConfig())
    assert now["teacher_fit"] is True
    stored = {k: v for k, v in now.items() if k != "teacher_fit"}
    assert D.upgrade(stored)["teacher_fit"] is False and not D.extends(stored, now)
    assert D.extends(stored, D.plain_dict(D.DistillConfig(teacher_fit=False)))


def test_a_teacher_set_without_max_flight_is_older_than_the_references_flight_cut():
    """A run stored between teacher_set (2026-12-21) and the reference's cut had flights uncut; a new
    config always states ``max_flight``, at the reference's value when not given, so no later default
    can change what a stored run means."""
    from saytap_eval.sim.controllers.mpc.params import MPCParams

    stored = {**D.plain_dict(D.DistillConfig()), "teacher_set": [["narrow_long", 0.95]]}
    assert D.upgrade(stored)["teacher_set"] == [["narrow_long", 0.95], ["max_flight", 0]]
    assert D.extends(stored, D.plain_dict(D.DistillConfig(teacher_set=(("narrow_long", 0.95), ("max_flight", 0)))))
    assert not D.extends(stored, D.plain_dict(D.DistillConfig()))  # the default cuts flights (2026-12-21)
    cut = D.DistillConfig(teacher_set=(("narrow_long", 0.95),))
    assert dict(cut.teacher_set)["max_flight"] == MPCParams().max_flight == cut.teacher.params().max_flight
    assert not D.extends(stored, D.plain_dict(cut))
    mf8 = {**stored, "teacher_set": [["narrow_long", 0.95], ["max_flight", 8]]}  # as dagger-keep-ppo-mf8 stored it
    assert D.upgrade(mf8)["teacher_set"] == mf8["teacher_set"] and D.extends(mf8, D.plain_dict(cut))
    assert D.extends(mf8, D.plain_dict(D.DistillConfig()))  # dagger-keep-ppo-fitmf8-d2 resumes under the default


def test_a_folder_in_use_or_with_other_settings_is_refused(tmp_path, tiny_distill):
    D.distill(tmp_path, tiny_distill(betas=(1.0,)), **TINY)
    with pytest.raises(UsageError, match="holds a distillation"):
        D.distill(tmp_path, tiny_distill(betas=(1.0,)), **TINY)
    with pytest.raises(UsageError, match="differs"):
        D.distill(tmp_path, tiny_distill(betas=(1.0,), epochs=2), resume=True, **TINY)
    with pytest.raises(UsageError, match="differs"):  # a stored round's beta cannot change
        D.distill(tmp_path, tiny_distill(betas=(0.5, 0.0)), resume=True, **TINY)
    (tmp_path / ".lock").write_text("1\n")  # pid 1 is alive and is not us
    with pytest.raises(UsageError, match="in use"):
        D.distill(tmp_path, tiny_distill(betas=(1.0,)), resume=True, **TINY)


def test_bad_settings_are_value_errors(tiny_distill):
    with pytest.raises(ValueError, match="betas"):
        tiny_distill(betas=(1.5,))
    with pytest.raises(ValueError, match="labels_per_round"):
        tiny_distill(labels_per_round=1)
    with pytest.raises(ValueError, match="mine_share must be a share"):
        tiny_distill(mine_share=1.5)
    with pytest.raises(ValueError, match="mine_draws must be"):
        tiny_distill(mine_draws=0)
    with pytest.raises(ValueError, match="mine_pool must be one of training, stress"):
        tiny_distill(mine_pool="hard")
    with pytest.raises(ValueError, match="teacher_screen must be one of off, stand, drop"):
        tiny_distill(teacher_screen="abstain")


@pytest.mark.parametrize("screen", ["stand", "drop"])
def test_a_screening_teacher_walks_each_episode_first_and_reaches_the_workers(tiny_distill, screen):
    t = tiny_distill(teacher_screen=screen).teacher
    assert t.screen == screen and t.screen_s == tiny_distill().sim.episode_steps * 0.02
    assert (tiny_distill().teacher.screen, tiny_distill().teacher.screen_s) == ("off", 0.0)
    built = t.build(tiny_distill().sim.obs)
    assert (built.screen, built.screen_s) == (t.screen, t.screen_s)


@pytest.mark.parametrize("flags, screen", [({}, "off"), ({"teacher_decline": True}, "stand"),
                                           ({"teacher_decline": False, "teacher_abstain": True}, "drop")])
def test_a_run_stored_with_the_two_screen_booleans_reads_as_its_screen(flags, screen):
    """Runs before 2026-12-25 stored ``teacher_decline`` and ``teacher_abstain``; each resumes as the
    ``teacher_screen`` it meant, and not as another."""
    stored = {**D.plain_dict(D.DistillConfig()), **flags}
    del stored["teacher_screen"]
    up = D.upgrade(stored)
    assert up["teacher_screen"] == screen and not {"teacher_decline", "teacher_abstain"} & set(up)
    for other in D.SCREENS:
        assert D.extends(stored, D.plain_dict(D.DistillConfig(teacher_screen=other))) is (other == screen)


def test_starting_from_a_student_that_sees_more_says_what_is_dropped(tmp_path, tiny_distill):
    """A run whose options lack the source's history still starts (its shared columns), and says so."""
    from dataclasses import asdict

    import torch

    from saytap_eval.sim.controllers.policy import build_mlp

    cfg = tiny_distill()
    hist = replace(cfg.sim, obs_history=2)
    torch.save({"mlp": build_mlp(in_dim=hist.obs.dim, hidden=cfg.hidden).state_dict(), "hidden": list(cfg.hidden),
                "meta": {"config": asdict(hist)}}, tmp_path / "hist.pt")
    mlp = build_mlp(in_dim=cfg.sim.obs.dim, hidden=cfg.hidden)
    said = D.start_from(mlp, tmp_path / "hist.pt", cfg.sim.obs.actor, cfg.hidden)
    assert "DROPS what it saw of obs_history" in said
    assert D.start_from(build_mlp(in_dim=hist.obs.dim, hidden=cfg.hidden), tmp_path / "hist.pt", hist.obs.actor,
                        cfg.hidden) == ""
    wider = D.start_from(build_mlp(in_dim=replace(hist, obs_history=3).obs.dim, hidden=cfg.hidden), tmp_path / "hist.pt",
                         replace(hist, obs_history=3).obs.actor, cfg.hidden)
    assert "adapted" in wider and "DROPS" not in wider


def test_a_history_student_starts_from_a_plain_one_and_acts_as_it_did(tmp_path, monkeypatch, tiny_distill):
    """``init_from`` maps the columns the two observations share; the history starts at zero weight."""
    import torch

    from saytap_eval.sim.obs import PROPRIO

    D.distill(tmp_path / "plain", tiny_distill(betas=(1.0,)), **TINY)
    plain = MLPPolicy(tmp_path / "plain" / "policy.pt")
    cfg = tiny_distill(betas=(0.0,), epochs=0, init_from=str(tmp_path / "plain" / "policy.pt"),
                       sim=replace(tiny_distill().sim, obs_history=2))
    seen = []
    collect_round = D.collect_round

    def spy(cfg, r, student, mined=None):
        seen.append(student is not None)
        return collect_round(cfg, r, student, mined)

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


def test_a_run_stored_before_an_option_existed_resumes_with_its_default(tiny_distill):
    stored = D.plain_dict(tiny_distill())
    del stored["init_from"], stored["sim"]["obs_history"]
    assert D.extends(stored, D.plain_dict(tiny_distill(betas=(1.0, 0.5, 0.0))))
    assert not D.extends(stored, D.plain_dict(tiny_distill(sim=replace(tiny_distill().sim, obs_history=1))))


def test_data_from_joins_another_runs_labels_and_checks_their_width(tmp_path, tiny_distill):
    """``data_from``: the other run's labels are in the first fit's data set; they are not copied."""
    D.distill(tmp_path / "a", tiny_distill(betas=(1.0,)), **TINY)
    theirs = len(np.load(tmp_path / "a" / "data" / "round_0.npz")["obs"])
    cfg_b = tiny_distill(betas=(0.0,), drop_before_fall=0, data_from=str(tmp_path / "a"),
                         init_from=str(tmp_path / "a" / "policy.pt"))
    rows = D.distill(tmp_path / "b", cfg_b, **TINY)
    assert rows[0]["labels"] == theirs + 32  # drop_before_fall 0: all 32 of its own are kept
    assert len(np.load(tmp_path / "b" / "data" / "round_0.npz")["obs"]) == 32
    assert json.loads((tmp_path / "b" / "meta.json").read_text())["labels_borrowed"] == theirs
    shutil.copyfile(tmp_path / "a" / "data" / "round_0.npz", tmp_path / "a" / "data" / "round_1.npz")
    with pytest.raises(UsageError, match=f"started with {theirs} labels from .*, which now holds {2 * theirs}"):
        D.distill(tmp_path / "b", replace(cfg_b, betas=(0.0, 0.0)), resume=True, **TINY)
    with pytest.raises(UsageError, match="111 values, this run's 153"):
        wider = replace(tiny_distill().sim, obs_history=1)
        D.distill(tmp_path / "c", tiny_distill(data_from=str(tmp_path / "a"), sim=wider), **TINY)
    assert not (tmp_path / "c").exists()  # refused before the folder was made
    with pytest.raises(UsageError, match="no data/round"):
        D.distill(tmp_path / "d", tiny_distill(data_from=str(tmp_path / "b" / "rounds")), **TINY)


def test_hard_draws_are_screened_with_the_current_student_and_reach_the_rounds_robots(tmp_path, tiny_distill,
                                                                                     monkeypatch):
    """``mine_share``: no screen before behaviour cloning (no student yet); before a DAgger round the
    current student is screened (its scratch file removed after), the pool reaches the round's
    environment (``A1Env.mix_in``) and its size the progress row."""
    from saytap_eval.sim import env as env_mod
    from saytap_eval.sim import patterns
    from saytap_eval.sim.train import mining

    hard = patterns.build("PRONK", 20, 0.5, 1.0)
    screened, mixed = [], []
    monkeypatch.setattr(mining, "screen", lambda path, sim, n, seed, pool: screened.append(
        (path.is_file(), MLPPolicy(path).obs.look_ahead, n, seed, pool)) or {"PRONK": [hard] * 6})
    real_mix = env_mod.A1Env.mix_in
    monkeypatch.setattr(env_mod.A1Env, "mix_in", lambda self, pool, share: mixed.append(
        (sorted(pool), len(pool["PRONK"]), share)) or real_mix(self, pool, share))
    rows = D.distill(tmp_path, tiny_distill(mine_share=0.5, mine_draws=7, seed=1), **TINY)
    assert screened == [(True, 16, 7, 1001, "training")]  # round 1 only, the seed's and the round's draws
    assert mixed == [(["PRONK"], 6, 0.5)]
    assert "mined" in rows[0] and rows[0]["mined"] == 0 and rows[1]["mined"] == 6
    assert not (tmp_path / "screen.pt").exists()
    plain = D.distill(tmp_path / "plain", tiny_distill(), **TINY)
    assert "mined" not in plain[1] and len(screened) == 1  # off by default: no screen, no column
    D.distill(tmp_path / "stress", tiny_distill(mine_share=0.5, mine_draws=7, mine_pool="stress"), **TINY)
    assert screened[-1][-1] == "stress"  # the pool asked for reaches the screen
