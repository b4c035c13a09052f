"""The run-folder contract (saytap_eval/runs/folder.py): typed records, torn lines, broken files, --out safety."""

import json
import subprocess
import sys
import textwrap
from dataclasses import replace
from pathlib import Path

import pytest

from fakes import FakeProvider
from saytap_eval.harness.run import sample_all
from saytap_eval.language.judge import trial_key
from saytap_eval.report.load import load_run
from saytap_eval.runs.config import default_config
from saytap_eval.runs.folder import (
    RESPONSES,
    SCHEMA_VERSION,
    TORN,
    RunFolderError,
    RunLock,
    TrialRecord,
    check_out_folder,
    read_config,
    read_summary,
    read_trials,
    write_trials,
)
from saytap_eval.runs.outputs import write_outputs

CFG = replace(default_config(), interfaces=("ours", "gait", "sinusoid"), commands=(1, 7, 10, 23, 26, 28), trials=5,
              simulate=False, concurrency=2)


def run(out, **kw):
    return sample_all(CFG, out, FakeProvider(), **kw)


def test_trial_key_is_the_one_spelling():
    assert trial_key("ours", 7, 2) == "ours:7:2"
    rec = TrialRecord(interface="gait", command=3, trial=4, status="ok")
    assert rec.key == "gait:3:4" and rec.to_dict()["id"] == "gait:3:4"


def test_every_line_is_a_versioned_trial_record(tmp_path):
    run(tmp_path / "r")
    lines = (tmp_path / "r" / RESPONSES).read_text().splitlines()
    assert len(lines) == 90
    for line in lines:
        d = json.loads(line)
        assert d["schema_version"] == SCHEMA_VERSION and d["id"] == trial_key(d["interface"], d["command"], d["trial"])
        assert TrialRecord.from_dict(d).key == d["id"]
    cfg = read_config(tmp_path / "r")
    assert cfg["tool"] == "saytap-eval" and cfg["schema_version"] == SCHEMA_VERSION


def test_torn_last_line_is_set_aside_and_its_trial_done_again(tmp_path, capsys):
    out = tmp_path / "r"
    full = write_outputs(out, run(out), {})
    path = out / RESPONSES
    data = path.read_bytes()
    path.write_bytes(data[:-60])  # a kill in the middle of the last line
    torn_key = json.loads(data.splitlines()[-1])["id"]
    again = FakeProvider()
    recs = sample_all(CFG, out, again, resume=True)
    assert len(again.calls) == 1 and torn_key in {r["id"] for r in recs}
    assert len(recs) == 90 and len(path.read_text().splitlines()) == 90
    assert all(json.loads(x) for x in path.read_text().splitlines())  # nothing glued onto the fragment
    assert (out / TORN).read_bytes().rstrip(b"\n") == data.splitlines()[-1][:-59]
    assert "incomplete" in capsys.readouterr().err
    (out / "summary.json").unlink()
    assert write_outputs(out, recs, {})["interfaces"] == full["interfaces"]


def test_a_line_that_is_not_json_names_file_and_line(tmp_path):
    out = tmp_path / "r"
    run(out)
    lines = (out / RESPONSES).read_text().splitlines(keepends=True)
    lines[3] = '{"interface": "ours", "comm{"interface": "ours"}\n'
    (out / RESPONSES).write_text("".join(lines))
    with pytest.raises(RunFolderError, match=r"responses.jsonl:4: not a JSON line"):
        read_trials(out)
    lines[3] = "[1, 2]\n"
    (out / RESPONSES).write_text("".join(lines))
    with pytest.raises(RunFolderError, match=r"responses.jsonl:4: not a JSON object"):
        read_trials(out)
    lines[3] = '{"interface": "ours"}\n'
    (out / RESPONSES).write_text("".join(lines))
    with pytest.raises(RunFolderError, match=r":4: not a trial record \(missing command, trial, status\)"):
        read_trials(out)


def test_newer_schema_is_refused(tmp_path):
    with pytest.raises(RunFolderError, match="newer"):
        TrialRecord.from_dict({"interface": "ours", "command": 1, "trial": 0, "status": "ok", "schema_version": 99})


def test_closed_loop_result_is_nested_json_and_read_back_by_the_report(tmp_path):
    out = tmp_path / "r"
    recs = run(out)
    sim = {"status": "ok", "fell": False, "contact_agreement": 0.9, "mean_vx": 0.48, "vx_error": 0.02,
           "contact_agreement_per_foot": {"FL": 0.9, "FR": 0.9, "RL": 0.9, "RR": 0.9}}
    for r in recs:
        if r["template"]:
            r["sim"] = dict(sim)
    write_outputs(out, recs, {"test": True})
    stored = [json.loads(x) for x in (out / RESPONSES).read_text().splitlines()]
    assert sum(1 for d in stored if d["sim"]) == sum(1 for r in recs if r["template"]) > 0
    assert all(d["sim"]["contact_agreement"] == 0.9 for d in stored if d["sim"])
    data = load_run(out)
    ran = [r for r in data.records if r.get("sim")]
    assert ran and all(r["sim_row"]["sim_status"] == "ok" and r["sim_row"]["contact_agreement"] == 0.9 for r in ran)


def test_write_trials_is_atomic_and_keeps_one_line_per_trial(tmp_path):
    out = tmp_path / "r"
    recs = run(out)
    write_trials(out, recs + recs[:3])
    assert not list(out.glob("*.tmp"))
    assert len(read_trials(out)) == 93  # write_trials writes what it is given; latest() dedups on read


@pytest.mark.parametrize("name,text,match", [
    ("config.json", "{not json", r"config.json:1: not valid JSON"),
    ("config.json", "[]", r"config.json:1: expected a JSON object"),
    ("config.json", '{"a": 1}', r"config.json:1: no 'identity' object"),
    ("summary.json", '{\n"interfaces": {\n', r"summary.json:3: not valid JSON"),
    ("summary.json", '{"x": 1}', r"summary.json:1: no 'interfaces'"),
])
def test_malformed_config_or_summary_is_a_clear_error(tmp_path, name, text, match):
    out = tmp_path / "r"
    write_outputs(out, run(out), {})
    (out / name).write_text(text)
    with pytest.raises(RunFolderError, match=match):
        (read_config if name == "config.json" else read_summary)(out)


def test_report_and_resume_on_broken_files_exit_2_without_traceback(tmp_path, capsys):
    from saytap_eval.cli.main import main

    out = tmp_path / "r"
    write_outputs(out, run(out), {})
    (out / "summary.json").write_text("{oops")
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 2
    assert "summary.json:1: not valid JSON" in capsys.readouterr().err
    (out / "config.json").write_text("{oops")
    args = ["run", "--no-sim", "--no-report", "--quiet", "--resume", str(out)]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "config.json:1: not valid JSON" in err and "Traceback" not in err


def test_out_refuses_a_foreign_folder_and_touches_nothing(tmp_path, capsys):
    from saytap_eval.cli.main import main

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "config.json").write_text('{"my": "settings"}')
    (mine / "scores.csv").write_text("precious\n")
    before = {p.name: p.read_bytes() for p in mine.iterdir()}
    assert main(["run", "--no-sim", "--no-report", "--quiet", "--commands", "1", "--out", str(mine)]) == 2
    assert "not a saytap-eval run" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in mine.iterdir()} == before
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(RunFolderError, match="is a file"):
        check_out_folder(afile, resume=False)
    with pytest.raises(RunFolderError, match="no such folder"):
        check_out_folder(tmp_path / "missing", resume=True)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        import os
        if os.access(ro, os.W_OK):  # running as root: permissions are not enforced
            pytest.skip("permissions are not enforced for this user")
        with pytest.raises(RunFolderError, match="not a writable folder"):
            check_out_folder(ro / "new", resume=False)
    finally:
        ro.chmod(0o700)


def test_empty_folder_and_a_folder_holding_only_a_lock_are_accepted(tmp_path):
    (tmp_path / "e").mkdir()
    assert check_out_folder(tmp_path / "e", resume=False) is None  # raises RunFolderError when refused
    (tmp_path / "e" / ".lock").write_text("123")
    assert check_out_folder(tmp_path / "e", resume=False) is None
    assert sorted(p.name for p in (tmp_path / "e").iterdir()) == [".lock"]  # the check writes nothing


def test_a_second_process_cannot_write_a_locked_run(tmp_path):
    out = tmp_path / "r"
    run(out)
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from saytap_eval.runs.folder import RunLock
        with RunLock({str(out)!r}):
            print("locked", flush=True)
            time.sleep(30)
    """)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        before = (out / RESPONSES).read_bytes()
        with pytest.raises(RunFolderError, match=rf"another saytap-eval process \(pid {holder.pid}\)"):
            sample_all(CFG, out, FakeProvider(), resume=True)
        assert (out / RESPONSES).read_bytes() == before
    finally:
        holder.kill()
        holder.wait()
    with RunLock(out), RunLock(out):  # free again once the holder died; re-entrant in one process
        pass


def test_reads_a_run_written_before_the_schema_was_versioned(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    old = {"id": "ours:1:0", "interface": "ours", "command": 1, "trial": 0, "status": "ok", "verdict": "correct",
           "raw_text": "x", "some_retired_field": 1}
    (out / RESPONSES).write_text(json.dumps(old) + "\n")
    [rec] = read_trials(Path(out))
    assert rec.verdict == "correct" and rec.schema_version == SCHEMA_VERSION
    assert rec.to_dict()["some_retired_field"] == 1  # unknown fields are kept, not dropped
