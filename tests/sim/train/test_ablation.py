"""The ablation options: `saytap-eval train` flags, variants, the card's changes, the ablation table and runner."""

import importlib.util
import json
from dataclasses import asdict, replace
from pathlib import Path

import pandas as pd
import pytest

from saytap_eval.sim.config import RewardScales, default_config, wide_config
from saytap_eval.sim.train.ablation import Variant, parse_variant, parse_variants, table

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("argv", [["--look-ahead", "0"], ["--look-ahead", "26"], ["--look-ahead", "2.5"],
                                  ["--look-ahead", "nan"], ["--foot-clearance", "-1"], ["--foot-clearance", "inf"],
                                  ["--clearance-height", "0"], ["--clearance-height", "0.5"],
                                  ["--reward", "contact"], ["--reward", "contac=-2"], ["--reward", "contact=x"],
                                  ["--reward", "contact=-1e9"], ["--reward", "foot_clearance=1"],
                                  ["--reward", "termination=5"], ["--reward", "termination=-2000"],
                                  ["--reward", "hip=0", "--reward", "hip=1"], ["--paper-share", "0"],
                                  ["--paper-share", "1"], ["--paper-share", "0.4", "--distribution", "paper"]])
def test_train_ablation_flags_are_checked_before_any_work(argv, capsys, tmp_path):
    pytest.importorskip("rsl_rl")
    from saytap_eval.cli.main import main

    assert main(["train", *argv, "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err.strip()
    assert argv[0] in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert not (tmp_path / "t").exists()


def test_train_flags_reach_the_environment_config(monkeypatch, tmp_path):
    pytest.importorskip("rsl_rl")
    import saytap_eval.cli.sim as train_mod  # patched where the command looks it up
    from saytap_eval.cli.main import main

    seen = {}
    monkeypatch.setattr(train_mod, "train", lambda out, envs, its, sim=None, **kw: seen.update(sim=sim))
    assert main(["train", "--look-ahead", "8", "--phase-input", "--foot-clearance", "0.5", "--clearance-height",
                 "0.1", "--privileged-critic", "--out", str(tmp_path / "t"), "--iterations", "1"]) == 0
    sim = seen["sim"]
    assert (sim.look_ahead, sim.phase_input, sim.rewards.foot_clearance, sim.clearance_height) == (8, True, 0.5, 0.1)
    assert sim.privileged_critic
    assert main(["train", "--reward", "contact=-2", "--reward", "lin_vel=1.5", "--foot-clearance", "0.5",
                 "--reward", "termination=-100", "--out", str(tmp_path / "t"), "--iterations", "1"]) == 0
    assert seen["sim"].rewards == replace(RewardScales(), contact=-2.0, lin_vel=1.5, foot_clearance=0.5,
                                          termination=-100.0)
    assert main(["train", "--out", str(tmp_path / "t"), "--iterations", "1"]) == 0
    sim = seen["sim"]
    assert (sim.look_ahead, sim.phase_input, sim.rewards, sim.clearance_height) == (5, False, RewardScales(), 0.08)
    assert not sim.privileged_critic and sim.paper_share is None
    assert main(["train", "--paper-share", "0.4", "--out", str(tmp_path / "t"), "--iterations", "1"]) == 0
    assert seen["sim"].paper_share == 0.4


def test_variants_parse_and_apply():
    vs = parse_variants("baseline, look_ahead=8,phase_input,foot_clearance=0.5+clearance_height=0.1")
    assert [v.name for v in vs] == ["baseline", "look_ahead=8", "phase_input", "foot_clearance=0.5+clearance_height=0.1"]
    base = wide_config()
    assert vs[0].apply(base) == base
    assert vs[1].apply(base).look_ahead == 8 and vs[2].apply(base).phase_input
    c = vs[3].apply(base)
    assert c.rewards.foot_clearance == 0.5 and c.clearance_height == 0.1 and c.rewards.contact == -1.0
    w = parse_variant("contact=-2+lin_vel=1.5").apply(base)
    assert (w.rewards.contact, w.rewards.lin_vel, w.rewards.hip) == (-2.0, 1.5, RewardScales().hip)
    assert parse_variant("look_ahead=8+phase_input").folder == "look_ahead=8+phase_input"
    p = parse_variant("privileged_critic").apply(base)
    assert p.privileged_critic and p.obs.actor == base.obs and replace(p, privileged_critic=False) == base
    assert not parse_variant("privileged_critic=false").apply(base).privileged_critic
    assert parse_variant("paper_share=0.4").apply(base).paper_share == 0.4 and base.paper_share is None
    assert Variant("a b/c").folder == "a_b_c"


@pytest.mark.parametrize("text,match", [("look_ahed=8", "unknown setting"), ("look_ahead", "needs a value"),
                                        ("look_ahead=0", "must be in"), ("look_ahead=2.5", "whole number"),
                                        ("foot_clearance=-1", "must be in"), ("phase_input=maybe", "true/false"),
                                        ("contact=-1000", "must be in"), ("paper_share=1", "must be in"),
                                        ("look_ahead=8+look_ahead=9", "twice"),
                                        ("baseline,baseline", "listed twice"),
                                        ("", "no variants")])
def test_bad_variants_are_one_line_errors(text, match):
    with pytest.raises(ValueError, match=match):
        parse_variants(text)


def _summary(goals_paper, goals_wide, agree=0.8):
    return pd.DataFrame([{"suite": "paper", "dynamics": "nominal", "runs": 20, "goals_met": goals_paper,
                          "agreement": agree, "falls": 1},
                         {"suite": "wide", "dynamics": "nominal", "runs": 245, "goals_met": goals_wide,
                          "agreement": agree, "falls": 3}])


def test_the_table_gives_each_suite_and_the_ratio_to_the_baseline():
    frame, text = table({"baseline": _summary(0.5, 0.0), "look_ahead=8": _summary(0.6, 0.2, 0.88)}, "baseline")
    row = frame.set_index("variant").loc["look_ahead=8"]
    assert row["paper_goals_ratio"] == pytest.approx(1.2) and row["wide_agreement_ratio"] == pytest.approx(1.1)
    assert row["wide_goals_ratio"] != row["wide_goals_ratio"]  # the baseline met no wide goals: no ratio
    lines = text.splitlines()
    assert lines[0].startswith("| variant | dynamics | paper goals met | x ref |") and len(lines) == 4
    assert "| baseline (ref) | nominal | 50% | 1.00 | 0.800 | 1.00 | 1/20 | 0% | - |" in text
    assert "| look_ahead=8 | nominal | 60% | 1.20 | 0.880 | 1.10 | 1/20 | 20% | - | 0.880 | 1.10 | 3/245 |" in text
    _, text = table({"baseline": _summary(0.5, 0.0)}, "baseline", iterations={"baseline": 300})
    assert text.splitlines()[0].startswith("| variant | dynamics | iterations |") and "| nominal | 300 | 50% |" in text


def test_the_card_lists_the_options_and_old_metadata_shows_no_change(tmp_path):
    from saytap_eval.sim.benchmark.card import _changes_section, write_card
    from saytap_eval.sim.config import SimConfig
    from saytap_eval.sim.obs import PAPER

    new = SimConfig(look_ahead=8, phase_input=True, rewards=RewardScales(foot_clearance=0.5), nthread=16)
    text = _changes_section({"config": json.loads(json.dumps(asdict(new)))})
    assert "- environment `look_ahead`: `8` (paper configuration: `5`)" in text
    assert "- environment `phase_input`: `true` (paper configuration: `false`)" in text
    assert "- environment `rewards.foot_clearance`: `0.5` (paper configuration: `0.0`)" in text
    assert "nthread" not in text and "`rewards`:" not in text
    old = asdict(default_config())  # a controller from before the options: no such fields, a shorter rewards dict
    for k in ("look_ahead", "phase_input", "clearance_height"):
        old.pop(k)
    old["rewards"].pop("foot_clearance")
    assert _changes_section({"config": old}) == ""
    frame = pd.DataFrame([{"suite": "paper", "dynamics": "nominal", "family": "TROT", "case": "TROT", "T": 26,
                           "duty": 0.5, "velocity": 0.5, "seed": 0, "seconds": 1.0, "contact_agreement": 0.9,
                           "chance_agreement": 0.5, "contact_kappa": 0.8, "stance_recall": 0.9, "swing_recall": 0.9,
                           "mean_vx": 0.5, "vx_error": 0.0, "heading_drift_deg": 0.0, "lateral_drift_m": 0.0,
                           "fall_time_s": None, "steps": 50, "fell": False, "status": "ok", "goals_met": True}])
    card = write_card(tmp_path, {("paper", "nominal"): frame}, meta={"config": asdict(new)}).read_text()
    assert "actor MLP 79 -> [512, 256, 128] -> 12" in card and "look-ahead 8 steps, phase input" in card
    card = write_card(tmp_path, {("paper", "nominal"): frame}, meta={}).read_text()
    assert f"actor MLP {PAPER.dim} -> [512, 256, 128] -> 12, ELU, used through the double pass)." in card
    privileged = {"config": asdict(SimConfig(privileged_critic=True))}  # the critic's option: not the weights'
    card = write_card(tmp_path, {("paper", "nominal"): frame}, meta=privileged).read_text()
    assert f"actor MLP {PAPER.dim} -> [512, 256, 128] -> 12, ELU, used through the double pass)." in card
    assert "- environment `privileged_critic`: `true` (paper configuration: `false`)" in card


def _ablate():
    spec = importlib.util.spec_from_file_location("ablate", ROOT / "bench" / "ablate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("extra", [["--variants", "baseline,bogus=1"], ["--variants", "baseline", "--envs", "0"],
                                   ["--variants", "baseline", "--seconds", "0"],
                                   ["--variants", "baseline", "--init-from", "/no/such/checkpoint.pt"],
                                   ["--variants", "baseline", "--dynamics", "moon"]])
def test_the_ablation_runner_checks_its_options_first(extra, tmp_path, capsys):
    mod = _ablate()
    argv = ["--iterations", "2", "--envs", "16", "--out", str(tmp_path / "o")]
    if "--envs" in extra:
        argv = ["--iterations", "2", "--out", str(tmp_path / "o")]
    with pytest.raises(SystemExit) as exc:
        mod.main(argv + extra)
    assert exc.value.code == 2 and not (tmp_path / "o").exists()
    assert "Traceback" not in capsys.readouterr().err


def test_the_ablation_runner_knows_a_finished_and_a_foreign_run(tmp_path):
    mod = _ablate()
    folder = tmp_path / "look_ahead=8"
    folder.mkdir()
    assert not mod.finished(folder, 2) and mod.stale_reason(folder, default_config(), None) is None
    sim = parse_variant("look_ahead=8").apply(default_config())
    (folder / "policy.pt").write_bytes(b"")
    (folder / "meta.json").write_text(json.dumps({"iterations": 2, "config": asdict(sim), "init_from": {}}))
    assert mod.finished(folder, 2) and not mod.finished(folder, 3)
    assert mod.stale_reason(folder, sim, None) is None
    assert "look_ahead is 8" in mod.stale_reason(folder, default_config(), None)
    assert "started from scratch" in mod.stale_reason(folder, sim, "ckpt.pt")
    older = asdict(sim)
    older.pop("privileged_critic")  # a run from before the option had its default
    (folder / "meta.json").write_text(json.dumps({"iterations": 2, "config": older, "init_from": {}}))
    assert mod.stale_reason(folder, sim, None) is None
    assert "privileged_critic is false" in mod.stale_reason(folder, replace(sim, privileged_critic=True), None)
