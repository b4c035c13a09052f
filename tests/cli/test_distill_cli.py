"""``saytap-eval distill``: bad arguments are one line and exit 2, before any simulation."""

import pytest

from saytap_eval.cli.main import main


@pytest.mark.parametrize("argv, says", [
    (["--betas", "1,2"], "--betas 2.0: must be in [0, 1]"),
    (["--betas", "1,x"], "--betas: comma-separated"),
    (["--labels-per-round", "0"], "--labels-per-round"),
    (["--look-ahead", "40"], "--look-ahead"),
    (["--workers", "0"], "--workers"),
    (["--history", "9"], "--history"),
    (["--drop-before-fall", "-1"], "--drop-before-fall"),
    (["--init-from", "no/such.pt"], "--init-from: no such file"),
    (["--data-from", "no/such/run"], "--data-from: no such folder"),
    (["--teacher-friction", "0"], "--teacher-friction"),
    (["--teacher-latency", "5"], "--teacher-latency 5"),
    (["--teacher-latency", "own"], "--teacher-latency: 'robot' or a number"),
    (["--max-latency", "5"], "--max-latency"),
    (["--episode-steps", "5"], "--episode-steps"),
    (["--friction-power", "0"], "--friction-power"),
    (["--friction-power", "11"], "--friction-power"),
    (["--mine-share", "1.5"], "--mine-share 1.5: must be in [0, 1]"),
    (["--mine-draws", "0"], "--mine-draws 0: must be in [1, 100000]"),
    (["--family-boost", "BOUND"], "--family-boost: FAMILY=FACTOR"),
    (["--family-boost", "=3"], "--family-boost: FAMILY=FACTOR"),
    (["--family-boost", "HOP=2"], "no family 'HOP'"),
    (["--family-boost", "BOUND=0"], "factor must be in"),
    (["--teacher-set", "narrow_long"], "--teacher-set: 'narrow_long' is not FIELD=VALUE"),
    (["--teacher-set", "narrow_long=wide"], "--teacher-set: 'narrow_long=wide': 'wide' is not a number"),
    (["--teacher-set", "narow_long=0.9"], "no field 'narow_long' (fields: catch_offset"),
    (["--teacher-set", "srb.horizon=2.5"], "'srb.horizon' takes a int, got 2.5"),
    (["--teacher-set", "hold_position='alway'"], "'hold_position' is one of always, never, standing"),
])
def test_bad_arguments_exit_2(argv, says, tmp_path, capsys):
    assert main(["distill", "--out", str(tmp_path / "d"), *argv]) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_an_unknown_teacher_position_is_an_argparse_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["distill", "--out", str(tmp_path / "d"), "--teacher-position", "walk"])
    assert exc.value.code == 2 and "invalid choice: 'walk'" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


@pytest.mark.parametrize("argv, says", [
    (["--iterations", "0"], "--iterations"),
    (["--init-std", "0"], "--init-std"),
    (["--cloning-coef", "-1"], "--cloning-coef"),
    (["--termination", "5"], "--termination"),  # a penalty: a reward for falling is refused
    (["--min-height", "0.5"], "--min-height"),  # above the standing trunk: every robot would have fallen
    (["--low-height", "5"], "--low-height"),  # a penalty: a reward for a low trunk is refused
    (["--height-floor", "0.5"], "--height-floor"),
    (["--friction-power", "-1"], "--friction-power"),
    ([], "--student: no policy.pt"),
    (["--labels-from", "no/such/run"], "--labels-from: no such folder"),
    (["--mine-share", "2"], "--mine-share 2.0: must be in [0, 1]"),
])
def test_finetune_bad_arguments_exit_2(argv, says, tmp_path, capsys):
    pytest.importorskip("rsl_rl")
    assert main(["finetune", "--student", str(tmp_path / "none"), "--out", str(tmp_path / "f"), *argv]) == 2
    assert says in capsys.readouterr().err
    assert not (tmp_path / "f").exists()


def test_options_reach_the_distillation_config(tmp_path, monkeypatch):
    """The run gets what was asked: the latency bound, the teacher's friction, the borrowed labels."""
    from saytap_eval.cli import distill as cli

    got = {}
    monkeypatch.setattr(cli, "distill", lambda out, cfg, **kw: got.update(cfg=cfg))
    (tmp_path / "other").mkdir()
    argv = ["--max-latency", "1", "--teacher-friction", "0.3", "--data-from", str(tmp_path / "other"),
            "--drop-before-fall", "0", "--teacher-latency", "robot"]
    assert main(["distill", "--out", str(tmp_path / "d"), *argv]) == 0
    cfg = got["cfg"]
    assert cfg.sim.randomization.max_latency_substeps == 1 and cfg.teacher_mu == 0.3
    assert cfg.teacher_latency == "robot"
    assert main(["distill", "--out", str(tmp_path / "d"), "--teacher-latency", "2"]) == 0
    assert got["cfg"].teacher_latency == 2  # a number, not the text "2"
    assert main(["distill", "--out", str(tmp_path / "d")]) == 0
    assert got["cfg"].teacher_latency == 0  # the default: the current state
    assert got["cfg"].teacher_fit is True and got["cfg"].teacher.build(got["cfg"].sim.obs).fit is True  # the default
    assert main(["distill", "--out", str(tmp_path / "d"), "--no-teacher-fit"]) == 0
    assert got["cfg"].teacher_fit is False and got["cfg"].teacher.fit is False
    assert got["cfg"].sim.family_boost == () and got["cfg"].sim.episode_steps == 400
    assert got["cfg"].sim.randomization.friction_power == 1.0  # uniform, as before the option
    assert main(["distill", "--out", str(tmp_path / "d"), "--friction-power", "2"]) == 0
    assert got["cfg"].sim.randomization.friction_power == 2.0
    assert main(["distill", "--out", str(tmp_path / "d"), "--episode-steps", "100"]) == 0
    assert got["cfg"].sim.episode_steps == 100
    assert main(["distill", "--out", str(tmp_path / "d"), "--family-boost", "bound=3", "--family-boost", "LIMP=2"]) == 0
    assert got["cfg"].sim.family_boost == (("BOUND", 3.0), ("LIMP", 2.0))
    assert cfg.data_from == str(tmp_path / "other") and cfg.drop_before_fall == 0
    assert cfg.mine_share == 0.0  # no hard draws unless asked
    assert main(["distill", "--out", str(tmp_path / "d"), "--mine-share", "0.3", "--mine-draws", "800"]) == 0
    assert got["cfg"].mine_share == 0.3 and got["cfg"].mine_draws == 800
    assert got["cfg"].mine_pool == "training"  # the run's own draws unless asked
    assert main(["distill", "--out", str(tmp_path / "d"), "--mine-share", "0.3", "--mine-pool", "stress"]) == 0
    assert got["cfg"].mine_pool == "stress"


@pytest.mark.parametrize("argv, screen", [([], "off"), (["--teacher-decline"], "stand"),
                                          (["--teacher-abstain"], "drop"), (["--teacher-screen", "drop"], "drop")])
def test_the_teacher_screen_flags_reach_the_config(argv, screen, tmp_path, monkeypatch):
    from saytap_eval.cli import distill as cli

    got = {}
    monkeypatch.setattr(cli, "distill", lambda out, cfg, **kw: got.update(cfg=cfg))
    assert main(["distill", "--out", str(tmp_path / "d"), *argv]) == 0
    assert got["cfg"].teacher_screen == screen


@pytest.mark.parametrize("argv", [["--teacher-decline", "--teacher-abstain"], ["--teacher-screen", "stand",
                                                                               "--teacher-abstain"]])
def test_two_teacher_screens_are_an_argparse_error(argv, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["distill", "--out", str(tmp_path / "d"), *argv])
    assert exc.value.code == 2 and "not allowed with argument" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_finetune_options_reach_the_finetune_config(tmp_path, monkeypatch):
    """--privileged-critic and --friction-power arrive; left out, the student's own (None) is kept."""
    pytest.importorskip("rsl_rl")
    from saytap_eval.sim.train import finetune as F

    got = {}
    monkeypatch.setattr(F, "finetune", lambda out, student, cfg, **kw: got.update(cfg=cfg))
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "policy.pt").write_bytes(b"")
    base = ["finetune", "--student", str(tmp_path / "s"), "--out", str(tmp_path / "f")]
    assert main(base) == 0
    assert got["cfg"].privileged_critic is None and got["cfg"].friction_power is None
    assert main([*base, "--privileged-critic", "--friction-power", "2"]) == 0
    assert got["cfg"].privileged_critic is True and got["cfg"].friction_power == 2.0
    assert main([*base, "--no-privileged-critic"]) == 0
    assert got["cfg"].privileged_critic is False
    assert got["cfg"].mine_share == 0.0
    assert main([*base, "--mine-share", "0.3", "--mine-draws", "400"]) == 0
    assert got["cfg"].mine_share == 0.3 and got["cfg"].mine_draws == 400
    assert got["cfg"].mine_pool == "training"
    assert main([*base, "--mine-share", "0.3", "--mine-pool", "stress"]) == 0
    assert got["cfg"].mine_pool == "stress"
    assert got["cfg"].family_boost is None  # the student's own
    assert main([*base, "--family-boost", "bound=3", "--family-boost", "TROT=2"]) == 0
    assert got["cfg"].family_boost == (("BOUND", 3.0), ("TROT", 2.0))


def test_teacher_set_options_go_over_the_default_fields():
    from saytap_eval.cli.distill import parse_teacher_set
    from saytap_eval.sim.train.distill import default_config

    d = default_config().teacher_set
    assert dict(parse_teacher_set([], d)) == {"narrow_long": 0.95, "max_flight": 8}  # the reference's
    assert dict(parse_teacher_set(["srb.horizon=24"], d)) == {"narrow_long": 0.95, "max_flight": 8, "srb.horizon": 24}
    assert dict(parse_teacher_set(["max_flight=0"], d)) == {"narrow_long": 0.95, "max_flight": 0}  # flights uncut
