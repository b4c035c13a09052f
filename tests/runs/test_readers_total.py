"""Every reader is total (issue 23 item 5): bad encoding, a wrong JSON type, deep nesting and an
oversize file are one error naming the file and line (exit 2 for a run folder the user gave), never
a traceback."""

import json

import pytest

from saytap_eval.cli.main import main
from saytap_eval.runs import jsonio
from saytap_eval.runs.folder import RESPONSES, RunFolderError, read_config, read_summary, read_trials
from saytap_eval.runs.outputs import read_baseline

DEEP = "[" * 100000 + "]" * 100000
NESTED = '{"interfaces": ' + "[" * 200 + "]" * 200 + "}"  # parses, but deeper than any file we write


def _run_folder(tmp_path, lines=None, config=None):
    out = tmp_path / "r"
    out.mkdir()
    (out / "config.json").write_text(config if config is not None else json.dumps({"identity": {"interfaces": ["ours"]}}))
    if lines is not None:
        (out / RESPONSES).write_bytes(lines)
    return out


@pytest.mark.parametrize("text,match", [
    (DEEP, r"config.json:1: nested too deeply"),
    (NESTED.replace("interfaces", "identity"), r"config.json:1: nested too deeply"),
    (b'{"identity": {"a": "\xff"}}', r"config.json:1: not valid UTF-8"),
    (b'{\n"identity":\n {"a": "\xc3"}}', r"config.json:3: not valid UTF-8"),
    ("[1, 2]", r"config.json:1: expected a JSON object"),
    ('{"identity": {}, "schema_version": "x"}', r"schema_version"),
])
def test_a_bad_config_is_one_error_naming_file_and_line(tmp_path, text, match):
    out = _run_folder(tmp_path, config=text.decode("latin-1") if isinstance(text, bytes) else text)
    if isinstance(text, bytes):
        (out / "config.json").write_bytes(text)
    with pytest.raises(RunFolderError, match=match):
        read_config(out)


@pytest.mark.parametrize("line,match", [
    (DEEP.encode(), r"responses.jsonl:1: nested too deeply"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "ok", "raw_text": "\xff"}', r":1: not valid UTF-8"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "ok", "raw_text": 5}', r":1: field 'raw_text'"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "ok", "usage": "x"}', r":1: field 'usage'"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "ok", "sim": [1]}', r":1: field 'sim'"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "ok", "verdict": {}}', r":1: field 'verdict'"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": 3}', r":1: field 'status'"),
    (b'{"interface": "ours", "command": 1, "trial": 0, "status": "maybe"}', r":1: status 'maybe'"),
])
def test_a_bad_trial_line_is_one_error_naming_file_and_line(tmp_path, line, match):
    out = _run_folder(tmp_path, lines=line + b"\n")
    with pytest.raises(RunFolderError, match=match):
        read_trials(out)


def test_resume_and_report_on_such_a_folder_exit_2_without_traceback(tmp_path, capsys):
    out = _run_folder(tmp_path, lines=DEEP.encode() + b"\n")
    (out / "summary.json").write_text(DEEP)
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 2
    assert main(["run", "--resume", str(out), "--quiet", "--no-report"]) == 2
    printed = capsys.readouterr()
    assert "Traceback" not in printed.err and "nested too deeply" in printed.err


def test_an_oversize_file_is_refused_before_it_is_read(tmp_path, monkeypatch):
    out = _run_folder(tmp_path, lines=b"x" * 5000 + b"\n")
    (out / "summary.json").write_text(json.dumps({"interfaces": {}, "pad": "y" * 5000}))
    monkeypatch.setattr(jsonio, "MAX_FILE_BYTES", 1000)
    monkeypatch.setattr(jsonio, "MAX_LINE_BYTES", 1000)
    with pytest.raises(RunFolderError, match="too large"):
        read_summary(out)
    with pytest.raises(RunFolderError, match=r"responses.jsonl: \d+ bytes is too large|responses.jsonl:1: a line"):
        read_trials(out)


@pytest.mark.parametrize("body,match", [
    (DEEP, "nested too deeply"),
    ('{"interfaces": {"ours": 3}}', "not a baseline"),
    ('{"interfaces": {"ours": {"basic": {"accuracy": "high"}}}}', "not a baseline"),
    ('{"interfaces": {"ours": {"basic": {"accuracy": 1, "noanswer_rate": 0}, "extended": {"accuracy": 1, '
     '"noanswer_rate": 0}, "per_command": {"1": {"accuracy": null}}}}}', "per_command"),
])
def test_a_bad_baseline_is_exit_2_before_sampling(tmp_path, capsys, body, match):
    b = tmp_path / "b.json"
    b.write_text(body)
    with pytest.raises(Exception, match=match):
        read_baseline(b)
    out = tmp_path / "r"
    assert main(["run", "--no-sim", "--no-report", "--quiet", "--baseline", str(b), "--out", str(out)]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("body", [DEEP, '{"m": {"input": 1, "output": ' + "[" * 5000 + "]" * 5000 + "}}", "\udcff"])
def test_a_bad_price_file_is_exit_2(tmp_path, capsys, body):
    from saytap_eval.runs.summary import load_prices

    p = tmp_path / "prices.json"
    p.write_bytes(body.encode("utf-8", "surrogateescape"))
    with pytest.raises(ValueError, match="price file"):
        load_prices(p)
