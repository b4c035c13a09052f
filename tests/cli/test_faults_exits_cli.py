"""`saytap-eval run` at the edges of the machine (issue 23): keys on resume, huge ranges, full disks,
signals, odd paths and broken recordings: a named exit code and one clear line, never a traceback."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from harness.live_run import live, no_traceback

from fakes import ScriptedServer, chat_body
from handwritten.answers import CORRECT_OURS
from saytap_eval.cli.main import main
from saytap_eval.runs.folder import RESPONSES, read_trials

REPLAY = ["run", "--no-sim", "--no-report", "--quiet"]
ROOT = Path(__file__).resolve().parents[2]
CANARY = "sk-canary-resume-0a1b2c3d4e5f"


def test_resume_reads_no_key_variable_unless_named_again(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SAYTAP_CANARY_KEY", CANARY)
    out = tmp_path / "r"
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1])), (500, {}, {"error": "x"}),
                         (400, {}, {"error": "x"})]) as server:
        assert main(live(server.url, out, "--api-key-env", "SAYTAP_CANARY_KEY")) == 0
        assert server.headers[0]["Authorization"] == f"Bearer {CANARY}"
        capsys.readouterr()
        # the folder names the variable in its config.json; resuming without naming it sends nothing
        lines = (out / RESPONSES).read_text().splitlines()
        (out / RESPONSES).write_text(lines[0] + "\n")  # one trial to do again
        server.script[:] = [(200, {}, chat_body(CORRECT_OURS[1]))]
        server.headers.clear()
        assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 0
        assert server.headers and all("Authorization" not in h for h in server.headers)
        err = no_traceback(capsys).err
        assert "sends no API key to 127.0.0.1" in err and "--api-key-env SAYTAP_CANARY_KEY" in err
        (out / RESPONSES).write_text(lines[0] + "\n")
        server.headers.clear()
        assert main(["run", "--quiet", "--no-report", "--resume", str(out), "--api-key-env", "SAYTAP_CANARY_KEY"]) == 0
        assert server.headers[0]["Authorization"] == f"Bearer {CANARY}"
        assert "sends the key in $SAYTAP_CANARY_KEY to 127.0.0.1" in no_traceback(capsys).err


def test_resume_of_an_openai_run_does_not_read_openai_api_key_by_itself(tmp_path, capsys, monkeypatch):
    import argparse

    from saytap_eval.cli.options import resume_args
    from saytap_eval.harness.providers import openai_key_env

    out = tmp_path / "r"
    out.mkdir()
    (out / "config.json").write_text(json.dumps({"identity": {"model": "openai/gpt-4o"},
                                                 "provider_options": {"base_url": "https://api.openai.com/v1",
                                                                      "api_key_env": "OPENAI_API_KEY"}}))
    args = argparse.Namespace(resume=str(out), model="replay", base_url=None, api_key_env=None)
    said = []
    new = resume_args(args, {"model": "replay", "base_url": None, "api_key_env": None}, say=said.append)
    assert openai_key_env(new.base_url, new.api_key_env) is None
    assert said and "sends no API key to api.openai.com" in said[0]


@pytest.mark.parametrize("spec", ["1-100000000", "99999999", "0", "1-9999999999999999999999", "-5"])
def test_a_huge_commands_range_is_exit_2_before_anything_is_allocated(tmp_path, capsys, spec):
    import tracemalloc

    tracemalloc.start()
    try:
        code = main(REPLAY + ["--commands", spec, "--out", str(tmp_path / "r")])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert code == 2
    assert "--commands" in no_traceback(capsys).err
    assert peak < 50_000_000


def test_an_unexpected_error_is_exit_4_with_one_line_and_a_traceback_file(capsys, monkeypatch):
    cli_main = sys.modules["saytap_eval.cli.main"]  # the package's `main` attribute is the function

    def boom():
        raise RuntimeError("a bug \x1b[2J here")

    monkeypatch.setattr(cli_main, "all_commands", boom)
    assert main(["commands"]) == 4
    err = no_traceback(capsys).err
    assert len(err.strip().splitlines()) == 1 and "internal error: RuntimeError: a bug" in err and "\x1b" not in err
    path = Path(err.split("the traceback is in ")[1].split(";")[0])
    assert path.is_file() and "Traceback" in path.read_text() and "RuntimeError" in path.read_text()
    path.unlink()


@pytest.mark.parametrize("err_no", ["ENOSPC", "EACCES"])
def test_a_full_disk_or_a_refused_write_is_exit_3_with_the_resume_hint(tmp_path, capsys, monkeypatch, err_no):
    import errno

    from saytap_eval.runs import folder

    real = folder.TrialLog.write
    calls = []

    def write(self, record):
        calls.append(record)
        if len(calls) > 2:
            raise OSError(getattr(errno, err_no), os.strerror(getattr(errno, err_no)), str(self.path))
        real(self, record)

    monkeypatch.setattr(folder.TrialLog, "write", write)
    out = tmp_path / "r"
    assert main(REPLAY + ["--commands", "1", "--out", str(out)]) == 3
    err = no_traceback(capsys).err
    assert len(err.strip().splitlines()) == 1, err
    assert os.strerror(getattr(errno, err_no)) in err and f"saytap-eval run --resume {out}" in err
    monkeypatch.setattr(folder.TrialLog, "write", real)
    assert main(REPLAY + ["--resume", str(out)]) == 0
    assert len(read_trials(out)) == 5


def test_a_full_disk_after_sampling_is_exit_3_not_a_traceback(tmp_path, capsys, monkeypatch):
    import errno

    import saytap_eval.runs.outputs as outputs

    def full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device", "summary.json")

    monkeypatch.setattr(outputs, "write_summary", full)
    assert main(REPLAY + ["--commands", "1", "--out", str(tmp_path / "r")]) == 3
    err = no_traceback(capsys).err
    assert "No space left on device" in err and "--resume" in err


def test_sigterm_prints_the_ctrl_c_hint_and_exits_143(tmp_path):
    out = tmp_path / "r"
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1]))], delay_s=0.5) as server:
        cmd = [sys.executable, "-m", "saytap_eval", "run", "--model", "openai/fake", "--base-url", server.url,
               "--commands", "1-8", "--trials", "5", "--concurrency", "1", "--no-sim", "--no-report", "--quiet",
               "--out", str(out)]
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
        try:
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline and not ((out / RESPONSES).exists() and (out / RESPONSES).read_text()):
                time.sleep(0.05)
            proc.send_signal(signal.SIGTERM)
            _, err = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert proc.returncode == 143, err
    assert "Traceback" not in err and f"--resume {out}" in err and "terminated" in err


def test_a_dangling_symlink_as_out_is_exit_2(tmp_path, capsys):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "gone")
    assert main(REPLAY + ["--commands", "1", "--out", str(link)]) == 2
    err = no_traceback(capsys).err
    assert "--out" in err and "symlink" in err
    assert not (tmp_path / "gone").exists()


@pytest.mark.parametrize("model", ["openai/..", "openai/.", "openai/a\\b", "openai/x\x00y"])
def test_a_recording_name_that_is_not_a_folder_name_is_refused_before_any_request(tmp_path, capsys, monkeypatch, model):
    monkeypatch.chdir(tmp_path)
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1]))]) as server:
        code = main(["run", "--model", model, "--base-url", server.url, "--record", "--commands", "1", "--trials", "1",
                     "--no-sim", "--no-report", "--quiet", "--out", str(tmp_path / "r")])
        assert not server.requests
    assert code == 2
    assert "recording" in no_traceback(capsys).err
    assert not (tmp_path / "results" / "manifest.json").exists() and not (tmp_path / "manifest.json").exists()


def _user_set(tmp_path, name, answers: bytes, manifest: bytes = b'{"model": "m"}'):
    folder = tmp_path / "results" / "recordings" / name
    folder.mkdir(parents=True)
    (folder / "answers.jsonl").write_bytes(answers)
    (folder / "manifest.json").write_bytes(manifest)
    return folder


@pytest.mark.parametrize("answers,manifest", [
    (b'{"key": "k", "text": "\xff\xfe bad utf-8"}\n', b'{"model": "m"}'),
    (b'{"key": "k", "text": "ok"}\n', b'[1, 2]'),
    (b'{"key": "k", "text": "ok"}\n', b'{"model": "\\u001b[2Jm"}'),
    (b"[" * 100000 + b"\n", b"{" * 5 + b'"a": ' * 0 + b"{}"),
])
def test_recordings_lists_every_set_even_a_broken_one(tmp_path, capsys, monkeypatch, answers, manifest):
    monkeypatch.chdir(tmp_path)
    _user_set(tmp_path, "broken", answers, manifest)
    assert main(["recordings"]) == 0
    printed = no_traceback(capsys)
    assert "replay/qwen2.5-coder" in printed.out and "replay/broken" in printed.out
    assert "\x1b" not in printed.out


@pytest.mark.parametrize("text", ["null", '{"a": 1}', "[1]", "3"])
def test_a_recorded_answer_whose_text_is_not_a_string_is_refused_with_file_and_line(tmp_path, text):
    from saytap_eval.harness.providers import FatalProviderError
    from saytap_eval.harness.recordings import read_answers

    folder = _user_set(tmp_path, "odd", f'{{"key": "k0", "text": "fine"}}\n{{"key": "k1", "text": {text}}}\n'.encode())
    with pytest.raises(FatalProviderError, match=r"answers.jsonl:2: .*text"):
        read_answers(folder)


@pytest.mark.parametrize("body", [b"\xff\xfe", b"[" * 100000, b'{"key": ' * 2000 + b"1"])
def test_an_unreadable_recording_is_exit_3_naming_the_file(tmp_path, capsys, monkeypatch, body):
    monkeypatch.chdir(tmp_path)
    _user_set(tmp_path, "junk", body + b"\n")
    assert main(REPLAY + ["--model", "replay/junk", "--commands", "1", "--out", str(tmp_path / "r")]) == 3
    assert "answers.jsonl:1" in no_traceback(capsys).err


def _finished_run(tmp_path):
    out = tmp_path / "run"
    assert main(REPLAY + ["--commands", "1", "--trials", "1", "--out", str(out)]) == 0
    return out


def test_report_out_is_protected_as_run_out_is(tmp_path, capsys):
    run = _finished_run(tmp_path)
    afile = tmp_path / "afile"
    afile.write_text("keep me")
    assert main(["report", str(run), "--out", str(afile)]) == 2
    assert "is a file" in no_traceback(capsys).err and afile.read_text() == "keep me"
    foreign = tmp_path / "site"
    foreign.mkdir()
    (foreign / "index.html").write_text("<html>my own page</html>")
    assert main(["report", str(run), "--out", str(foreign)]) == 2
    err = no_traceback(capsys).err
    assert "not a saytap-eval report" in err and "index.html" in err
    assert (foreign / "index.html").read_text() == "<html>my own page</html>"
    ours = tmp_path / "rep"
    assert main(["report", str(run), "--out", str(ours)]) == 0
    assert main(["report", str(run), "--out", str(ours)]) == 0  # a report folder the tool wrote: written again
    capsys.readouterr()
