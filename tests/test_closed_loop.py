"""`run` executes the recorded templates with the shipped controller and reports closed-loop figures."""

import json

import pandas as pd
import pytest

from saytap_eval.cli import main
from saytap_eval.paths import policy_dir

pytestmark = pytest.mark.skipif(not (policy_dir() / "policy.pt").exists(), reason="no shipped controller in policy/")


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
