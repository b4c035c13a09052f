"""Feasibility (issue 19): accepted templates walked by a reference controller, labelled per trial and
summarized per interface. The reference here is a tiny fake behind the real boundary: it realizes
every template exactly (a perfect controller), or nothing (a robot that falls at once)."""

import numpy as np
import pandas as pd
import pytest

from saytap_eval.experiment.feasibility import CONTROLLER_FAILED, DECLINED, UNWALKABLE, WALKED, add_reference, label
from saytap_eval.language.constants import CONTROL_HZ
from saytap_eval.runs.feasibility import format_reference, reference_summary
from saytap_eval.runs.summary import clustered_interval, scores_frame, summarize
from saytap_eval.sim import metrics as M
from saytap_eval.sim.controllers.base import ReferenceController

TROT = ["11111111111110000000000000", "00000000000001111111111111",
        "00000000000001111111111111", "11111111111110000000000000"]


class FakeReference(ReferenceController):
    """Realizes the template exactly at its velocity (``perfect``), or falls at the first step."""

    name = "fake-reference"

    def __init__(self, perfect: bool):
        self.perfect = perfect

    def rollout(self, templates, seconds, seed, dynamics, progress=None):
        n, H = len(templates), int(round(seconds * CONTROL_HZ))
        desired = np.stack([M.desired_series(t.pattern, H) for t in templates]).astype(np.uint8)
        steps = np.full(n, H if self.perfect else 1)
        vx = np.stack([np.full(H, t.velocity) for t in templates])
        return {"desired": desired, "realized": desired.copy() if self.perfect else np.zeros_like(desired),
                "vx": vx, "pos": np.zeros((n, H, 3)), "yaw": np.zeros((n, H)), "steps": steps,
                "status": np.array(["ok" if self.perfect else "fell"] * n, dtype=object), "horizon": H}


def record(trial, verdict, learned_realized, rows=TROT, velocity=0.5, command=10):
    return {"interface": "ours", "command": command, "trial": trial, "status": "ok", "verdict": verdict,
            "template": rows, "velocity": velocity, "sim": {"realized_verdict": learned_realized}}


def test_labels():
    assert label("correct", "incorrect") == WALKED
    assert label("incorrect", "correct") == CONTROLLER_FAILED
    assert label("incorrect", "incorrect") == UNWALKABLE and label(None, None) == UNWALKABLE
    # stood on by the learned controller's envelope: not its failure to walk, and not unwalkable
    assert label("incorrect", "correct", declined=True) == DECLINED == label("incorrect", "incorrect", declined=True)


@pytest.mark.parametrize("perfect,expected", [(True, CONTROLLER_FAILED), (False, UNWALKABLE)])
def test_accepted_templates_are_walked_once_and_labelled(perfect, expected):
    pytest.importorskip("mujoco")
    recs = [record(0, "correct", "correct"), record(1, "correct", "incorrect"), record(2, "incorrect", "incorrect")]
    said = []
    out = add_reference(recs, 3.0, FakeReference(perfect), say=said.append)
    assert "1 distinct accepted templates (2 trials)" in said[0]  # two trials, one template: one rollout
    assert out[0]["feasibility"] == WALKED and out[1]["feasibility"] == expected
    assert "reference" not in out[2] and "feasibility" not in out[2]  # a rejected answer is not walked
    assert out[1]["reference"]["realized_verdict"] == ("correct" if perfect else "incorrect")
    assert out[1]["reference"]["controller"] == "fake-reference"


def test_the_summary_counts_labels_and_the_references_realized_accuracy():
    frame = pd.DataFrame({"command": [10, 10, 11, 11], "kind": ["basic"] * 4, "template_key": ["a", "a", "b", "c"],
                          "correct": [True, True, True, False],
                          "reference_verdict": ["correct", "correct", "incorrect", None],
                          "feasibility": [WALKED, CONTROLLER_FAILED, UNWALKABLE, None]})
    ref = reference_summary(frame, clustered_interval)
    assert ref["accepted_trials"] == 3 and ref["reference_walks"] == 2
    assert ref["feasible_share"] == pytest.approx(2 / 3, abs=1e-4)
    assert ref["feasible_share_distinct"] == 0.5  # templates a (walked) and b (not)
    assert ref["labels"] == {WALKED: 1, CONTROLLER_FAILED: 1, UNWALKABLE: 1, DECLINED: 0}
    assert ref["basic"]["realized_accuracy"] == 0.5  # 2 of 4 trials: accepted and walked by the reference
    assert reference_summary(frame.assign(feasibility=None), clustered_interval) is None


def test_a_run_summary_has_the_reference_block_and_its_table():
    pytest.importorskip("mujoco")
    recs = add_reference([record(0, "correct", "incorrect"), record(1, "incorrect", "incorrect")], 3.0,
                         FakeReference(True), say=lambda *a: None)
    for r in recs:
        r["sim"] = None  # the learned controller's full result is not needed for the labels' summary
    summary = summarize(scores_frame(recs))
    ref = summary["interfaces"]["ours"]["reference"]
    assert ref["labels"][CONTROLLER_FAILED] == 1 and ref["basic"]["realized_accuracy"] == 0.5
    assert "ours" in format_reference(summary) and "ctl fail" in format_reference(summary)


class SetReference(FakeReference):
    """The perfect fake with settings, as the MPC describes itself."""

    def describe(self):
        return {"policy": self.name, "settings_id": "0123456789ab", "settings": {"max_flight": 8}}


def test_each_walked_record_names_the_references_settings():
    pytest.importorskip("mujoco")
    recs = [record(0, "correct", "incorrect"), record(1, "incorrect", "incorrect")]
    named = add_reference(recs, 3.0, SetReference(True), say=lambda *a: None)
    assert named[0]["reference"]["settings_id"] == "0123456789ab" and "reference" not in named[1]
    plain = add_reference(recs, 3.0, FakeReference(True), say=lambda *a: None)
    assert plain[0]["reference"]["settings_id"] is None  # a reference without settings says so


def test_a_run_records_the_mpc_settings_its_reference_columns_were_walked_with(tmp_path):
    """End to end with the real MPC (one command, 1 s): the records carry the settings' id and the
    summary the settings behind it, so two runs' reference columns can be told apart later."""
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    from saytap_eval.cli.main import main
    from saytap_eval.report.page import write_report
    from saytap_eval.runs.folder import read_summary, read_trials
    from saytap_eval.sim.controllers.mpc.reference import MPCReference

    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "10", "--sim-seconds", "1", "--quiet", "--no-report",
                 "--out", str(out)]) == 0
    walked = [r.to_dict() for r in read_trials(out) if r.to_dict().get("reference")]
    assert walked, "no accepted trial of command 10 was walked by the reference"
    want = MPCReference().describe()
    assert {r["reference"]["settings_id"] for r in walked} == {want["settings_id"]}
    assert read_summary(out)["controller_settings"] == {want["settings_id"]: want["settings"]}
    page = write_report([out], tmp_path / "report")
    assert f"mpc (settings {want['settings_id']})" in page.read_text()
