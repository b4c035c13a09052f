"""Recording and replay: keyed by request hash + trial, no network, loud misses, no errors recorded."""

import json
from dataclasses import replace

import pytest

from fakes import FakeProvider
from saytap_eval.harness.providers import ChatRequest, Completion, FatalProviderError
from saytap_eval.harness.recordings import RecordingWriter, ReplayProvider
from saytap_eval.harness.run import sample_all
from saytap_eval.runs.config import default_config

CFG = replace(default_config(), interfaces=("ours", "gait"), commands=(1, 10, 26), trials=5, simulate=False)


def test_record_then_replay_reproduces_the_run(tmp_path, no_network):
    rec = RecordingWriter(tmp_path / "rec", {"model": "fake-model", "provider": "fake"})
    live = sample_all(CFG, tmp_path / "live", FakeProvider(), recorder=rec)
    rec.close()
    replay = ReplayProvider(folder=tmp_path / "rec")
    assert len(replay) == 30
    again = sample_all(CFG, tmp_path / "replay", replay)
    key = lambda r: (r["interface"], r["command"], r["trial"])  # noqa: E731
    assert [(key(r), r["raw_text"], r["verdict"]) for r in sorted(live, key=key)] == \
           [(key(r), r["raw_text"], r["verdict"]) for r in sorted(again, key=key)]


def test_missing_recording_names_the_key_and_how_to_record(tmp_path):
    rec = RecordingWriter(tmp_path / "rec", {"model": "fake-model"})
    rec.close()
    replay = ReplayProvider(folder=tmp_path / "rec")
    req = ChatRequest("m", "Input: x", 0.5, 256, 1, 4)
    with pytest.raises(FatalProviderError) as exc:
        replay.complete(req)
    assert req.key() in str(exc.value) and "--record" in str(exc.value)


def test_trial_index_is_part_of_the_key():
    a = ChatRequest("m", "p", 0.5, 256, seed=1, trial=0)
    b = ChatRequest("m", "p", 0.5, 256, seed=1, trial=1)
    assert a.key() != b.key()


def test_empty_answers_are_never_recorded(tmp_path):
    rec = RecordingWriter(tmp_path / "rec", {"model": "m"})
    rec.write(ChatRequest("m", "p", 0.5, 256, 1, 0), Completion(text="  "), {})
    rec.write(ChatRequest("m", "p", 0.5, 256, 1, 1), Completion(text="Output: 0"), {})
    rec.close()
    assert len(ReplayProvider(folder=tmp_path / "rec")) == 1


def test_a_later_session_with_other_provenance_is_added_to_the_manifest_not_over_it(tmp_path):
    first = {"model": "m", "endpoint": "llama_cpp.server", "gguf_sha256": "abc"}
    later = dict(first, endpoint="llama-server, version: 1")
    RecordingWriter(tmp_path / "rec", first).close()
    same = RecordingWriter(tmp_path / "rec", first)  # same provenance: the manifest is unchanged, lines unmarked
    same.write(ChatRequest("m", "p", 0.5, 256, 1, 0), Completion(text="Output: 0"), {})
    same.close()
    for _ in range(2):  # the second time reuses addition 1 instead of appending it again
        rec = RecordingWriter(tmp_path / "rec", later)
        rec.write(ChatRequest("m", "p", 0.5, 256, 1, 1), Completion(text="Output: 1"), {})
        rec.close()
    manifest = json.loads((tmp_path / "rec" / "manifest.json").read_text())
    assert manifest["endpoint"] == "llama_cpp.server" and len(manifest["additions"]) == 1
    assert manifest["additions"][0]["endpoint"] == "llama-server, version: 1"
    lines = [json.loads(x) for x in (tmp_path / "rec" / "answers.jsonl").read_text().splitlines()]
    assert [ln.get("provenance") for ln in lines] == [None, 1, 1]


def _user_set(cwd, name):
    """A user's recording set under ./results/recordings, recorded from the fake (sorts before the shipped one)."""
    from saytap_eval.paths import recordings_dir

    rec = RecordingWriter(recordings_dir() / name, {"model": name, "provider": "fake"})
    sample_all(replace(CFG, interfaces=("ours",), commands=(1,)), cwd / "live", FakeProvider(), recorder=rec)
    rec.close()


def test_user_recordings_never_change_the_default(tmp_path, monkeypatch, no_network, capsys):
    from saytap_eval.cli.main import main
    from saytap_eval.harness.recordings import DEFAULT_SET, find_set, recording_sets

    monkeypatch.chdir(tmp_path)
    _user_set(tmp_path, "aaa-mine")
    assert find_set(None).name == DEFAULT_SET and find_set(None).origin == "shipped"
    assert {(s.name, s.origin) for s in recording_sets()} >= {(DEFAULT_SET, "shipped"), ("aaa-mine", "user")}
    run = ["run", "--no-sim", "--no-report", "--quiet", "--commands", "1"]
    assert main(run + ["--out", "a"]) == 0
    assert json.loads((tmp_path / "a" / "config.json").read_text())["provider"]["recording"] == DEFAULT_SET
    assert main(run + ["--out", "b", "--model", "replay/aaa-mine"]) == 0
    assert json.loads((tmp_path / "b" / "config.json").read_text())["provider"]["recording"] == "aaa-mine"
    capsys.readouterr()
    assert main(["recordings"]) == 0
    out = capsys.readouterr().out
    assert f"replay/{DEFAULT_SET}" in out and "shipped, default" in out and "replay/aaa-mine" in out and "(user:" in out
    assert main(run + ["--out", "c", "--model", "replay/nope"]) == 3
    assert "no recording set 'nope'; available:" in capsys.readouterr().err
