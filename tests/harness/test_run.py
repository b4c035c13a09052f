"""The run loop with a fake provider: distinct trials, tidy files, kill-and-resume, config checks."""

from dataclasses import replace

import pandas as pd
import pytest

from fakes import FakeProvider
from saytap_eval.harness.run import ConfigMismatch, plan, sample_all
from saytap_eval.runs.config import default_config
from saytap_eval.runs.folder import RunFolderError
from saytap_eval.runs.outputs import write_outputs

CFG = replace(default_config(), interfaces=("ours", "gait", "sinusoid"), commands=(1, 7, 10, 23, 26), trials=5,
              simulate=False, concurrency=3)


def scored(out, records):
    return write_outputs(out, records, {"test": True})


def test_five_trials_are_five_distinct_requests(tmp_path):
    fake = FakeProvider()
    sample_all(CFG, tmp_path / "r", fake)
    keys = [(r.prompt, r.trial) for r in fake.calls]
    assert len(keys) == len(set(keys)) == 3 * 5 * 5
    by_prompt = {}
    for r in fake.calls:
        by_prompt.setdefault(r.prompt, set()).add((r.seed, r.key()))
    assert all(len(v) == 5 for v in by_prompt.values())


def test_responses_file_holds_every_field(tmp_path):
    recs = sample_all(CFG, tmp_path / "r", FakeProvider())
    need = {"interface", "command", "trial", "model", "provider", "temperature", "seed", "prompt_version", "raw_text",
            "finish_reason", "usage", "latency_s", "retries", "parse_status", "template", "velocity", "verdict", "reason"}
    assert all(need <= set(r) for r in recs)
    summary = scored(tmp_path / "r", recs)
    assert set(summary["interfaces"]) == {"ours", "gait", "sinusoid"}
    df = pd.read_csv(tmp_path / "r" / "scores.csv")
    assert len(df) == 75 and set(df["verdict"]) <= {"correct", "incorrect", "noanswer"}
    ours = summary["interfaces"]["ours"]
    assert ours["basic"]["trials"] == 20 and ours["extended"]["trials"] == 5
    assert ours["basic"]["noanswer_rate"] > 0  # the fake answers junk to some seeds
    basic = df[(df["interface"] == "ours") & (df["kind"] == "basic") & (df["status"] == "ok")]
    assert ours["basic"]["accuracy"] == round(float(basic["correct"].mean()), 4)  # the trials' own share, not a copy
    lo, hi = ours["basic"]["ci95"]
    assert 0 < ours["basic"]["accuracy"] < 1 and lo < ours["basic"]["accuracy"] < hi  # a mixed result has a real interval


def test_kill_and_resume_gives_the_uninterrupted_result(tmp_path):
    full = scored(tmp_path / "full", sample_all(CFG, tmp_path / "full", FakeProvider()))
    with pytest.raises(KeyboardInterrupt):
        sample_all(CFG, tmp_path / "cut", FakeProvider(fail_after=17))
    lines = (tmp_path / "cut" / "responses.jsonl").read_text().splitlines()
    assert 10 <= len(lines) <= 17
    resumed = FakeProvider()
    recs = sample_all(CFG, tmp_path / "cut", resumed, resume=True)
    assert len(resumed.calls) == 75 - len(lines)
    again = scored(tmp_path / "cut", recs)
    assert again["interfaces"] == full["interfaces"]


def test_torn_last_line_is_ignored_on_resume(tmp_path):
    sample_all(CFG, tmp_path / "r", FakeProvider(fail_after=75))
    with open(tmp_path / "r" / "responses.jsonl", "a") as fh:
        fh.write('{"interface": "ours", "comm')
    assert len(sample_all(CFG, tmp_path / "r", FakeProvider(), resume=True)) == 75


def test_resume_refuses_a_changed_configuration(tmp_path):
    sample_all(CFG, tmp_path / "r", FakeProvider())
    with pytest.raises(ConfigMismatch, match="temperature"):
        sample_all(replace(CFG, temperature=0.9), tmp_path / "r", FakeProvider(), resume=True)
    with pytest.raises(RunFolderError, match="already holds a run"):
        sample_all(CFG, tmp_path / "r", FakeProvider())


def test_failed_trials_are_errors_and_the_run_goes_on(tmp_path):
    from saytap_eval.harness.providers import ProviderError

    class Flaky(FakeProvider):
        def complete(self, request):
            if request.trial == 2:
                raise ProviderError("HTTP 503 after 6 attempts")
            return super().complete(request)

    recs = sample_all(CFG, tmp_path / "r", Flaky())
    errors = [r for r in recs if r["status"] == "error"]
    assert len(errors) == 15 and all(r["verdict"] is None for r in errors)
    summary = scored(tmp_path / "r", recs)
    assert summary["interfaces"]["ours"]["errors"] == 5
    # resume retries only the failed trials
    again = FakeProvider()
    sample_all(CFG, tmp_path / "r", again, resume=True)
    assert len(again.calls) == 15 and {r.trial for r in again.calls} == {2}


def test_plan_covers_every_interface_command_and_trial():
    jobs = plan(CFG)
    assert len({j.key for j in jobs}) == 75
    assert len({j.prompt_version for j in jobs}) == 15
