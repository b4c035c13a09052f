"""bench/student_pipeline.py: its steps, what it skips on a second run, and a failed step, with a fake subprocess."""

import subprocess

import pytest


@pytest.fixture
def pipe(bench_script, tmp_path, monkeypatch):
    """The script with bench/students/ in tmp_path, a start student and labels, and a recording fake subprocess."""
    mod = bench_script("student_pipeline")
    monkeypatch.setattr(mod, "ROOT", tmp_path)
    monkeypatch.setattr(mod, "STUDENTS", tmp_path / "students")
    for folder in ("start", "labels"):
        (tmp_path / folder).mkdir()
        (tmp_path / folder / "policy.pt").write_bytes(b"weights")
    (tmp_path / "labels" / "data").mkdir()
    (tmp_path / "labels" / "data" / "round_0.npz").write_bytes(b"labels")
    calls, fail = [], set()

    def fake_run(cmd, stdout, stderr, cwd):
        step = ("finetune" if "finetune" in cmd else "card" if "saytap_eval.sim.benchmark.card" in cmd
                else "replay" if any(c.endswith("replay_controllers.py") for c in cmd) else "ablation")
        calls.append((step, cmd))
        stdout.write(f"{step} output\n")
        if step in fail:
            return subprocess.CompletedProcess(cmd, 1)
        if step == "finetune":
            out = tmp_path / cmd[cmd.index("--out") + 1]
            out.mkdir(parents=True, exist_ok=True)
            (out / "policy.pt").write_bytes(b"student")
        if step == "card":
            (tmp_path / cmd[cmd.index("saytap_eval.sim.benchmark.card") + 1] / "CARD.md").write_text("card")
        return subprocess.CompletedProcess(cmd, 0)

    monkeypatch.setattr(mod.subprocess, "run", fake_run)
    mod.calls, mod.fail = calls, fail
    mod.argv = ["s1", "--labels-from", str(tmp_path / "labels"), "--student", str(tmp_path / "start"), "--seed", "1"]
    return mod


def test_runs_the_four_steps_in_order_and_a_second_run_nothing(pipe, tmp_path):
    assert pipe.main(pipe.argv + ["--finetune-arg=--termination", "--finetune-arg=-300"]) == 0
    assert [s for s, _ in pipe.calls] == ["finetune", "card", "replay", "ablation"]
    finetune = pipe.calls[0][1]
    assert finetune[finetune.index("--seed") + 1] == "1" and "--resume" not in finetune
    assert finetune[-2:] == ["--termination", "-300"]
    folder = tmp_path / "students" / "s1"
    assert (folder / "policy.pt").read_bytes() == b"student" and not (folder / "training" / "policy.pt").exists()
    assert (folder / "training" / "finetune.log").read_text() == "finetune output\n"
    assert (folder / "replay.md").read_text() == "replay output\n" and (folder / "distill_ablation.md").is_file()
    replay = pipe.calls[2][1]
    assert "s1=students/s1/policy.pt" in replay and any(c.startswith("v4=") for c in replay)  # run from the repository
    assert "dagger-keep+ppo+dagger-s1+ppo=students/s1/policy.pt" in pipe.calls[3][1]
    pipe.calls.clear()
    assert pipe.main(pipe.argv) == 0 and pipe.calls == []


def test_a_failed_step_leaves_no_result_and_the_rerun_goes_on_from_it(pipe, tmp_path, capsys):
    pipe.fail.add("replay")
    with pytest.raises(SystemExit) as exc:
        pipe.main(pipe.argv)
    folder = tmp_path / "students" / "s1"
    assert "replay failed (exit 1)" in str(exc.value) and (folder / "replay.md.part").is_file()
    assert not (folder / "replay.md").exists() and not (folder / "distill_ablation.md").exists()
    pipe.fail.clear()
    pipe.calls.clear()
    assert pipe.main(pipe.argv) == 0 and [s for s, _ in pipe.calls] == ["replay", "ablation"]


def test_new_weights_make_the_measurements_stale(pipe, tmp_path):
    assert pipe.main(pipe.argv) == 0
    folder = tmp_path / "students" / "s1"
    weights = folder / "policy.pt"
    later = (folder / "CARD.md").stat().st_mtime + 10
    import os

    os.utime(weights, (later, later))  # weights newer than every measurement of them
    pipe.calls.clear()
    assert pipe.main(pipe.argv) == 0 and [s for s, _ in pipe.calls] == ["card", "replay", "ablation"]


def test_a_checkpoint_without_weights_resumes_the_finetune_and_dry_run_runs_nothing(pipe, tmp_path, capsys):
    training = tmp_path / "students" / "s1" / "training"
    training.mkdir(parents=True)
    (training / "checkpoint.pt").write_bytes(b"ckpt")
    assert pipe.main(pipe.argv + ["--dry-run"]) == 0 and pipe.calls == []
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[:2] for line in out] == [["finetune", "runs:"], ["card", "runs:"], ["replay", "runs:"],
                                                  ["ablation", "runs:"]]
    assert "--resume" in out[0]


def test_bad_arguments_exit_2_before_anything_runs(pipe, tmp_path, capsys):
    for argv, said in ((["s1", "--labels-from", str(tmp_path / "nowhere")], "not a distill run folder"),
                       (pipe.argv[:1] + ["--labels-from", str(tmp_path / "labels"), "--student", str(tmp_path)], "--student"),
                       (pipe.argv[:1] + ["--labels-from", str(tmp_path / "start"), "--student", str(tmp_path / "start")],
                        "no data/round_*.npz"),
                       (["bad/name"] + pipe.argv[1:], "letters, digits"),
                       (pipe.argv + ["--compare", str(tmp_path / "labels")], "benchmark_summary.csv"),
                       (pipe.argv + ["--replay-policy", f"s1={tmp_path / 'start' / 'policy.pt'}"], "the student's own name")):
        with pytest.raises(SystemExit) as exc:
            pipe.main(argv)
        assert exc.value.code == 2 and said in capsys.readouterr().err
    assert pipe.calls == [] and not (tmp_path / "students").exists()
