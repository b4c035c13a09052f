"""`train --resume` continues only the run it was given: other settings are refused before any work."""

import json
from dataclasses import asdict, replace

import pytest

from saytap_eval.sim.config import PPOConfig, RewardScales, wide_config
from saytap_eval.sim.train.ppo import config_difference


def _meta(sim, ppo=None) -> dict:
    meta = {"config": json.loads(json.dumps(asdict(sim)))}
    if ppo is not None:
        meta["ppo"] = asdict(ppo)
    return meta


def test_the_same_settings_have_no_difference_and_machine_fields_may_change():
    sim, ppo = wide_config(), PPOConfig(entropy_coef=0.003)
    assert config_difference(_meta(sim, ppo), sim, ppo) is None
    assert config_difference(_meta(sim, ppo), replace(sim, num_envs=2048, nthread=16), replace(ppo, bf16=True)) is None


@pytest.mark.parametrize("change,needle", [
    (lambda s, p: (replace(s, distribution="paper"), p), "its distribution is \"wide\", this run's \"paper\""),
    (lambda s, p: (replace(s, rewards=replace(RewardScales(), contact=-2.0)), p), "its rewards is"),
    (lambda s, p: (s, replace(p, entropy_coef=0.01)), "its PPO entropy_coef is 0.003, this run's 0.01"),
])
def test_another_setting_is_named(change, needle):
    sim, ppo = wide_config(), PPOConfig(entropy_coef=0.003)
    assert needle in config_difference(_meta(sim, ppo), *change(sim, ppo))


def test_a_field_older_runs_lack_counts_as_its_default():
    sim = wide_config()
    old = _meta(sim)
    old["config"].pop("privileged_critic")
    old["config"]["rewards"].pop("foot_clearance")  # nested too
    assert config_difference(old, sim) is None  # no "ppo" in very old metas: not compared
    assert "privileged_critic" in config_difference(old, replace(sim, privileged_critic=True))


def test_resume_with_other_options_exits_2_and_keeps_the_run(tmp_path, capsys):
    pytest.importorskip("rsl_rl")
    from saytap_eval.cli.main import main

    out = tmp_path / "run"
    out.mkdir()
    (out / "checkpoint.pt").write_bytes(b"not read: refused first")
    meta = _meta(wide_config(), PPOConfig(entropy_coef=0.003))
    (out / "meta.json").write_text(json.dumps(meta))
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["train", "--resume", "--out", str(out), "--envs", "4", "--iterations", "1",
                 "--entropy-coef", "0.003", "--reward", "contact=-2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "cannot resume" in err and "rewards" in err and len(err.splitlines()) == 1
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
