"""CI regression: replay the shipped recordings through the whole `run` pipeline, network blocked,
and compare the summary with the stored baseline. Drift in a prompt, parser or checker fails here."""

import json
from pathlib import Path

import pytest

from saytap_eval.cli.main import main
from saytap_eval.cli.run import RERECORD_HINT
from saytap_eval.harness.recordings import DEFAULT_SET, find_set
from saytap_eval.runs.outputs import compare_baseline

BASELINE = Path(__file__).parents[1] / "baselines" / "replay_summary.json"
BASELINE_STRUCTURED = Path(__file__).parents[1] / "baselines" / "replay_summary_structured.json"


def test_shipped_recordings_cover_the_whole_experiment():
    shipped = find_set(None)  # the default set, by name
    assert shipped.name == DEFAULT_SET and shipped.origin == "shipped"
    folder = shipped.folder
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["provider"] == "local" and len(manifest["gguf_sha256"]) == 64 and manifest["temperature"] == 0.5
    lines = [json.loads(x) for x in (folder / "answers.jsonl").read_text().splitlines()]
    for structured in (False, True):  # free text and --structured: each its own request, keyed apart
        some = [r for r in lines if bool(r.get("structured", False)) == structured]
        keys = {(r["interface"], r["command"], r["trial"]) for r in some}
        assert len(keys) == len(some) == 4 * 30 * 5, f"structured={structured}"  # ours, gait, sinusoid, phase
        assert len({r["seed"] for r in some}) == len(some)  # five trials = five distinct requests
    assert len({r["key"] for r in lines}) == len(lines) == 2 * 4 * 30 * 5


@pytest.mark.parametrize("answer_format,baseline", [("free", BASELINE), ("structured", BASELINE_STRUCTURED)])
def test_replay_matches_the_baseline(answer_format, baseline, tmp_path, no_network, capsys):
    out = tmp_path / "run"
    code = main(["run", "--interface", "all", "--answer-format", answer_format, "--no-sim", "--no-report", "--quiet",
                 "--out", str(out), "--baseline", str(baseline)])
    # a replay miss stops the run before summary.json: show its message (trial, prompt version, fix)
    assert (out / "summary.json").exists(), "the replay did not finish:\n" + capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["interfaces"]) == ["ours", "gait", "sinusoid", "phase"]
    fell, moved = compare_baseline(summary, json.loads(baseline.read_text()))
    assert not fell and not moved, f"replayed scores drifted from tests/baselines/{baseline.name}:\n" + \
        "\n".join(fell + moved) + "\n" + RERECORD_HINT
    assert code == 0


def test_ci_exit_status_tells_fell_from_failed(tmp_path, no_network):
    base = json.loads(BASELINE.read_text())
    for e in base["interfaces"].values():
        e["basic"]["accuracy"] = 1.0
        for pc in e["per_command"].values():
            pc["accuracy"] = 1.0
    higher = tmp_path / "higher.json"
    higher.write_text(json.dumps(base))
    assert main(["run", "--interface", "ours", "--no-sim", "--no-report", "--quiet", "--out", str(tmp_path / "a"),
                 "--baseline", str(higher)]) == 1  # scores fell below the baseline
    assert main(["run", "--interface", "ours", "--no-sim", "--no-report", "--quiet", "--out", str(tmp_path / "b"),
                 "--temperature", "0.7"]) == 3  # the tool failed: nothing recorded for that request
