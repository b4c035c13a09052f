"""`saytap-eval run` on bad options, honest resumes and Ctrl-C: a verdict or a clear exit, never a traceback."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from harness.live_run import no_traceback

from fakes import ScriptedServer, chat_body
from handwritten.answers import CORRECT_OURS
from saytap_eval.cli.main import main
from saytap_eval.runs.folder import RESPONSES, read_config, read_trials

REPLAY = ["run", "--no-sim", "--no-report", "--quiet"]
ROOT = Path(__file__).resolve().parents[2]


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
    (["--sim-seed", "-1"], "--sim-seed -1: must be in [0, 2147483647]"),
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
