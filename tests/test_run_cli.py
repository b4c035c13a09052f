"""`saytap-eval run` on bad input: a clear message, exit 2, and nothing already written is lost."""

import json

from saytap_eval.cli import main

REPLAY = ["run", "--no-sim", "--no-report", "--quiet"]


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(REPLAY + ["--interface", "nope"]) == 2
    assert "registered: ours, gait, sinusoid" in capsys.readouterr().err
    assert main(REPLAY + ["--commands", "1,x"]) == 2
    assert main(REPLAY + ["--commands", "99"]) == 2
    assert main(REPLAY + ["--model", "gpt-4"]) == 2
    assert main(REPLAY + ["--model", "local/x"]) == 2
    assert "needs --gguf" in capsys.readouterr().err


def test_resume_with_another_configuration_is_refused_and_keeps_the_run(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--out", str(out)]) == 0
    before = (out / "responses.jsonl").read_text()
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-4", "--resume", str(out)]) == 2
    assert "configuration changed in commands" in capsys.readouterr().err
    assert (out / "responses.jsonl").read_text() == before
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--out", str(out)]) == 2  # would overwrite
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-3", "--resume", str(out)]) == 0
    assert len((out / "responses.jsonl").read_text().splitlines()) == 15


def test_first_line_says_replay(tmp_path, capsys):
    assert main(["run", "--no-sim", "--no-report", "--commands", "1", "--out", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("Replaying recorded answers")
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["interfaces"]["ours"]["basic"]["trials"] == 5
