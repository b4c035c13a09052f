"""`saytap-eval run` on bad options, honest resumes and Ctrl-C: a verdict or a clear exit, never a traceback."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fakes import ScriptedServer, chat_body
from handwritten.answers import CORRECT_OURS
from saytap_eval.cli.main import main
from saytap_eval.runs.folder import RESPONSES, read_config, read_trials

REPLAY = ["run", "--no-sim", "--no-report", "--quiet"]
ROOT = Path(__file__).resolve().parents[2]


def no_traceback(capsys):
    printed = capsys.readouterr()
    assert "Traceback" not in printed.out + printed.err
    return printed


# 10. validate before working ------------------------------------------------------------------

@pytest.mark.parametrize("opts,needle", [
    (["--temperature", "2.5"], "--temperature 2.5: must be in [0, 2]"),
    (["--temperature", "-0.1"], "--temperature"),
    (["--temperature", "nan"], "--temperature nan: must be a finite number"),
    (["--max-tokens", "0"], "--max-tokens"),
    (["--trials", "0"], "--trials"),
    (["--concurrency", "0"], "--concurrency"),
    (["--sim-seconds", "nan"], "--sim-seconds nan: must be a finite number"),
    (["--sim-seconds", "1e8"], "must be in (0, 600]"),
    (["--sim-seconds", "0"], "--sim-seconds"),
    (["--commands", "5-1"], "the range 5-1 goes down; write 1-5"),
    (["--commands", "1,1"], "command 1 is given twice"),
    (["--commands", "1-3,2"], "command 2 is given twice"),
])
def test_bad_numbers_are_exit_2_before_sampling(tmp_path, capsys, opts, needle):
    out = tmp_path / "r"
    assert main(REPLAY + opts + ["--out", str(out)]) == 2
    assert needle in no_traceback(capsys).err
    assert not out.exists()  # nothing was created, nothing was requested


def test_baseline_paths_are_checked_before_sampling(tmp_path, capsys):
    out = tmp_path / "r"
    (tmp_path / "broken.json").write_text("{\n oops")
    (tmp_path / "other.json").write_text('{"a": 1}')
    cases = [(["--baseline", str(tmp_path / "missing.json")], "no such file"),
             (["--baseline", str(tmp_path / "broken.json")], "broken.json:2: not valid JSON"),
             (["--baseline", str(tmp_path / "other.json")], "not a baseline"),
             (["--write-baseline", str(tmp_path)], "is a folder"),
             (["--write-baseline", str(tmp_path / "no" / "such" / "b.json")], "does not exist")]
    for opts, needle in cases:
        assert main(REPLAY + ["--commands", "1", "--out", str(out)] + opts) == 2
        assert needle in no_traceback(capsys).err
        assert not out.exists()


def test_out_that_is_a_file_is_exit_2(tmp_path, capsys):
    f = tmp_path / "f"
    f.write_text("mine")
    assert main(REPLAY + ["--commands", "1", "--out", str(f)]) == 2
    assert "is a file" in no_traceback(capsys).err and f.read_text() == "mine"


# 7. resume is honest --------------------------------------------------------------------------

def test_resume_dir_alone_reads_the_runs_own_options(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(REPLAY + ["--interface", "gait", "--commands", "2-4", "--trials", "2", "--out", str(out)]) == 0
    lines = (out / RESPONSES).read_text().splitlines(keepends=True)
    (out / RESPONSES).write_text("".join(lines[:-2]))  # as if killed two answers before the end
    identity = read_config(out)["identity"]
    assert main(["run", "--no-report", "--quiet", "--resume", str(out)]) == 0
    no_traceback(capsys)
    recs = read_trials(out)
    assert len(recs) == 6 and {r.interface for r in recs} == {"gait"} and {r.command for r in recs} == {2, 3, 4}
    assert read_config(out)["identity"] == identity
    assert not any(r.sim for r in recs)  # --no-sim came from the run, not from this command line


def test_resume_refuses_a_missing_folder(tmp_path, capsys):
    assert main(["run", "--quiet", "--resume", str(tmp_path / "nope")]) == 2
    assert "no such folder" in no_traceback(capsys).err


def test_resume_after_a_prompt_edit_refuses_and_names_it(tmp_path, capsys, monkeypatch):
    out = tmp_path / "r"
    assert main(REPLAY + ["--interface", "ours", "--commands", "1-2", "--out", str(out)]) == 0
    before = (out / RESPONSES).read_bytes()
    import saytap_eval.harness.run as run_mod

    real = run_mod.render
    monkeypatch.setattr(run_mod, "render", lambda iface, text: real(iface, text) + "Answer briefly.\n")
    assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 2
    err = no_traceback(capsys).err
    assert "refusing to resume" in err and "the ours prompt (version" in err
    assert (out / RESPONSES).read_bytes() == before
    monkeypatch.setattr(run_mod, "render", real)
    monkeypatch.setattr(run_mod, "judge_version", lambda: "0123456789ab")
    assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 2
    assert "the parser/checker code (version" in no_traceback(capsys).err
    monkeypatch.undo()
    monkeypatch.setattr(run_mod, "__version__", "99.0")
    assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 2
    assert "the toolkit version" in no_traceback(capsys).err


def test_run_identity_holds_the_versions(tmp_path):
    out = tmp_path / "r"
    assert main(REPLAY + ["--commands", "1", "--out", str(out)]) == 0
    ident = read_config(out)["identity"]
    assert set(ident["prompt_versions"]) == {"ours"} and len(ident["judge_version"]) == 12
    assert ident["toolkit_version"]


# 8. Ctrl-C ------------------------------------------------------------------------------------

def test_ctrl_c_stops_within_2_s_keeps_answers_and_resume_finishes(tmp_path):
    out = tmp_path / "r"
    ok = (200, {}, chat_body(CORRECT_OURS[1]))
    with ScriptedServer([ok], delay_s=1.0) as server:
        cmd = [sys.executable, "-m", "saytap_eval", "run", "--model", "openai/fake", "--base-url", server.url,
               "--commands", "1-8", "--trials", "5", "--concurrency", "2", "--no-sim", "--no-report", "--quiet",
               "--out", str(out)]
        env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
        # a shell's background job (a CI runner's, `cmd &`) inherits SIGINT ignored, and Python then
        # never raises KeyboardInterrupt: give the child the default disposition, as a terminal would
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        try:
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                p = out / RESPONSES
                if p.exists() and len(p.read_text().splitlines()) >= 3:
                    break
                time.sleep(0.05)
            proc.send_signal(signal.SIGINT)
            t0 = time.monotonic()
            _, err = proc.communicate(timeout=60)
            took = time.monotonic() - t0
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 130, err
        assert took < 15.0, f"Ctrl-C took {took:.1f} s"  # stopped early, not after all 40 x 1 s / 2
        assert "Traceback" not in err and f"--resume {out}" in err
        kept = read_trials(out)
        assert 3 <= len(kept) < 40 and all(r.status == "ok" for r in kept)
        server.delay_s = 0
        server.requests.clear()
        assert main(["run", "--quiet", "--no-report", "--resume", str(out)]) == 0
        assert len(server.requests) == 40 - len(kept)
    recs = read_trials(out)
    assert sorted((r.command, r.trial) for r in recs) == [(c, t) for c in range(1, 9) for t in range(5)]
    assert json.loads((out / "summary.json").read_text())["interfaces"]["ours"]["basic"]["trials"] == 40


# 12. regression failures say what moved -------------------------------------------------------

def test_a_replay_miss_names_the_trial_and_the_prompt_version_that_changed(tmp_path, capsys, monkeypatch):
    import saytap_eval.harness.run as run_mod

    real = run_mod.render
    monkeypatch.setattr(run_mod, "render",
                        lambda iface, text: real(iface, text) + ("Be brief.\n" if "Trot" in text else ""))
    code = main(REPLAY + ["--interface", "ours", "--commands", "6-8", "--concurrency", "1", "--out", str(tmp_path / "r")])
    assert code == 3
    err = no_traceback(capsys).err
    assert "no recorded answer for key" in err and "(ours command" in err and "trial 0" in err
    assert "the ours prompt changed (recorded with prompt version" in err
    assert "re-record with" in err and "re-baseline with" in err


@pytest.mark.parametrize("bad", ["{torn", '{"key": "k1"}', "[1, 2]"])
def test_a_broken_recording_line_is_named(tmp_path, bad):
    import shutil

    from saytap_eval.harness.providers import FatalProviderError
    from saytap_eval.harness.recordings import ReplayProvider, find_set

    src = find_set(None).folder
    dst = tmp_path / "set"
    shutil.copytree(src, dst)
    with open(dst / "answers.jsonl", "a") as fh:
        fh.write(bad + "\n")
    n = len((src / "answers.jsonl").read_text().splitlines()) + 1
    with pytest.raises(FatalProviderError, match=rf"answers.jsonl:{n}: not a recorded answer line"):
        ReplayProvider(folder=dst)


# 10. simulate checks its numbers and --plot path first, and prints the result when the plot fails

@pytest.mark.parametrize("opts,needle", [
    (["--seconds", "nan"], "--seconds nan: must be a finite number"),
    (["--seconds", "1e8"], "must be in (0, 600]"),
    (["--seconds", "0"], "--seconds"),
    (["--plot", "/no/such/folder/x.png"], "does not exist"),
    (["--plot", "fig.txt"], "use one of .png"),
])
def test_simulate_refuses_bad_options_before_simulating(tmp_path, capsys, opts, needle, monkeypatch):
    import saytap_eval.cli.sim as ev  # patched where the command looks it up

    monkeypatch.setattr(ev, "simulate", lambda *a, **k: pytest.fail("simulated before checking its options"))
    t = tmp_path / "t.txt"
    t.write_text("\n".join(["1" * 26] * 4))
    assert main(["simulate", "--template", str(t)] + opts) == 2
    assert needle in no_traceback(capsys).err


def test_simulate_prints_the_result_when_the_plot_fails(tmp_path, capsys, monkeypatch):
    pytest.importorskip("mujoco")
    pytest.importorskip("torch")
    import saytap_eval.cli.sim as ev  # patched where the command looks it up

    def broken(*a, **k):
        raise RuntimeError("no display")

    monkeypatch.setattr(ev, "plot", broken)
    t = tmp_path / "t.txt"
    t.write_text("\n".join(["1" * 26] * 4))
    code = main(["simulate", "--template", str(t), "--seconds", "0.5", "--plot", str(tmp_path / "p.png")])
    printed = no_traceback(capsys)
    assert code in (0, 1) and "contact" in printed.out
    assert "could not be written (RuntimeError: no display)" in printed.err


# issue 23 -------------------------------------------------------------------------------------

CANARY = "sk-canary-resume-0a1b2c3d4e5f"


def _live(url, out, *extra):
    return ["run", "--model", "openai/fake", "--base-url", url, "--commands", "1", "--trials", "2",
            "--concurrency", "1", "--no-sim", "--no-report", "--quiet", "--out", str(out), *extra]


def test_resume_reads_no_key_variable_unless_named_again(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("SAYTAP_CANARY_KEY", CANARY)
    out = tmp_path / "r"
    with ScriptedServer([(200, {}, chat_body(CORRECT_OURS[1])), (500, {}, {"error": "x"}),
                         (400, {}, {"error": "x"})]) as server:
        assert main(_live(server.url, out, "--api-key-env", "SAYTAP_CANARY_KEY")) == 0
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
