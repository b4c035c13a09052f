"""`run` executes the recorded templates with the shipped controller and reports closed-loop figures."""

import json

import pandas as pd
import pytest

from saytap_eval.cli.main import main
from saytap_eval.paths import policy_dir

pytestmark = pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller in policy/")


def test_run_with_simulation_adds_closed_loop_results(tmp_path):
    pytest.importorskip("mujoco")
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours,gait", "--commands", "1,10", "--sim-seconds", "2", "--quiet",
                 "--out", str(out), "--no-report"]) == 0
    df = pd.read_csv(out / "scores.csv")
    executed = df[df["sim_status"].notna()]
    assert len(executed) >= 10
    assert executed["contact_agreement"].between(0, 1).all()
    summary = json.loads((out / "summary.json").read_text())
    cl = summary["interfaces"]["ours"]["closed_loop"]
    assert cl["all"]["executed"] == len(executed[executed["interface"] == "ours"])
    assert (out / "sim_series.npz").exists()
    # chance-corrected numbers beside agreement (issue 8): the all-feet-down level, kappa, recalls, drift
    for col in ("chance_agreement", "contact_kappa", "stance_recall", "swing_recall", "heading_drift_deg",
                "lateral_drift_m", "fall_time_s"):
        assert col in df.columns, col
    assert executed["chance_agreement"].between(0, 1).all()
    stands = executed[executed["chance_agreement"] == 1.0]  # all-ones templates: kappa is undefined
    assert len(stands) and stands["contact_kappa"].isna().all()
    assert executed.loc[executed["chance_agreement"].between(0, 1, inclusive="neither"), "contact_kappa"].notna().all()
    for key in ("chance_agreement", "contact_kappa", "stance_recall", "swing_recall", "abs_heading_drift_deg",
                "abs_lateral_drift_m"):
        assert key in cl["all"], key


def test_run_dynamics_option_lists_and_rejects_bad_presets(tmp_path, capsys, monkeypatch):
    assert main(["run", "--dynamics", "list", "--quiet"]) == 0
    assert "damped" in capsys.readouterr().out
    assert main(["run", "--dynamics", "icy", "--quiet", "--out", str(tmp_path / "a")]) == 2
    assert "registered: nominal, damped" in capsys.readouterr().err  # the registry lists the names
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    assert main(["run", "--dynamics", "menagerie", "--quiet", "--out", str(tmp_path / "b")]) == 2
    assert "MENAGERIE_ROOT" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()  # refused before any sampling


def test_run_dynamics_reaches_the_closed_loop(tmp_path):
    pytest.importorskip("mujoco")
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "10", "--trials", "1", "--sim-seconds", "1",
                 "--dynamics", "damped", "--quiet", "--out", str(out), "--no-report"]) == 0
    df = pd.read_csv(out / "scores.csv")
    assert (df.loc[df["sim_status"].notna(), "dynamics"] == "damped").all()


def test_run_policy_option_picks_the_controller_and_is_part_of_the_run(tmp_path, capsys):
    pytest.importorskip("mujoco")
    from saytap_eval.runs.folder import read_config, read_trials

    paper = policy_dir() / "paper" / "policy.pt"
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "10", "--trials", "1", "--sim-seconds", "1",
                 "--policy", str(paper), "--quiet", "--out", str(out), "--no-report"]) == 0
    executed = [r for r in read_trials(out) if r.controller]
    assert executed and all(r.controller["path"] == str(paper) for r in executed)
    assert "sim_policy" in json.dumps(read_config(out))
    # the default controller is no option in the run's identity (runs from before --policy resume alike)
    assert main(["run", "--interface", "ours", "--commands", "10", "--trials", "1", "--no-sim", "--quiet",
                 "--out", str(tmp_path / "plain"), "--no-report"]) == 0
    assert "sim_policy" not in json.dumps(read_config(tmp_path / "plain"))


@pytest.mark.parametrize("content", [None, b"not weights"])
def test_a_bad_run_policy_is_exit_2_before_any_sampling(tmp_path, capsys, content):
    bad = tmp_path / "bad.pt"
    if content is not None:
        bad.write_bytes(content)
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "10", "--trials", "1", "--policy", str(bad),
                 "--quiet", "--out", str(out), "--no-report"]) == 2
    err = capsys.readouterr().err.strip()
    assert str(bad) in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert not (out / "trials.jsonl").exists()
