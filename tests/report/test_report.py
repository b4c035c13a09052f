"""The HTML report: built from run folders, escapes model text, works offline, compares runs."""

import json
import re
from dataclasses import replace

import pandas as pd
import pytest

from fakes import FakeProvider
from saytap_eval.cli.main import main
from saytap_eval.experiment.runner import OutputOptions, run_experiment
from saytap_eval.harness.providers import Completion
from saytap_eval.language import paper
from saytap_eval.paths import policy_dir
from saytap_eval.report import write_report
from saytap_eval.runs.config import default_config

CFG = replace(default_config(), interfaces=("ours", "gait"), commands=(1, 6, 10, 20, 26), trials=3, simulate=False)


class Hostile(FakeProvider):
    """HAND-WRITTEN hostile answers: model text that tries to inject markup."""

    def complete(self, request):
        if request.trial == 1:
            return Completion(text="<script>alert('x')</script><img src=x onerror=alert(1)> Output: 0.5")
        return super().complete(request)


def make_run(path, provider):
    return run_experiment(CFG, provider=provider, output=OutputOptions(out=path, report=False)).out


def test_report_escapes_model_text_and_loads_nothing_external(tmp_path):
    run = make_run(tmp_path / "run", Hostile())
    page = write_report([run], tmp_path / "rep")
    html = page.read_text()
    assert "<script>" not in html and "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;" in html
    assert "onerror=alert" not in html.replace("&lt;img src=x onerror=alert(1)&gt;", "")
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert (page.parent / src).is_file(), src


def test_report_holds_provenance_accuracy_and_wrong_answers(tmp_path):
    page = write_report([make_run(tmp_path / "run", FakeProvider())], tmp_path / "rep")
    html = page.read_text()
    for needle in ("Provenance", "temperature", "prompt_versions", "Incorrect and unreadable", "accuracy.png",
                   "templates_r0_ours.png", "paper (GPT-4)"):
        assert needle in html, needle


def test_two_runs_side_by_side(tmp_path):
    a = make_run(tmp_path / "a", FakeProvider())
    b = make_run(tmp_path / "b", Hostile())
    html = write_report([a, b], tmp_path / "rep").read_text()
    assert html.count("<h2>Run:") == 2 and "templates_r1_gait.png" in html


def test_report_without_closed_loop_says_so_in_the_extended_table(tmp_path):
    html = write_report([make_run(tmp_path / "run", FakeProvider())], tmp_path / "rep").read_text()
    assert "Extended commands: what the paper" in html and "closed loop not run" in html
    assert "Jumping up and down" in html  # the paper's Table 2 text for command 26


def test_run_with_closed_loop_reports_realized_accuracy_and_the_extended_table(tmp_path, capsys):
    # The real pipeline: replayed answers, the shipped controller, 3 s rollouts (the settled 2 s cover T <= 100).
    pytest.importorskip("mujoco")
    if not (policy_dir() / "default.toml").exists():
        pytest.skip("no shipped controller in policy/")
    out = tmp_path / "run"
    assert main(["run", "--interface", "ours", "--commands", "1,10,26-30", "--sim-seconds", "3", "--out", str(out),
                 "--no-report"]) == 0
    header = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("interface"))
    assert "basic acc" in header and "realized" in header
    summary = json.loads((out / "summary.json").read_text())["interfaces"]["ours"]
    df = pd.read_csv(out / "scores.csv")
    passed = df["realized_verdict"].eq("correct")
    assert summary["basic"]["realized_accuracy"] == round(float(passed[df["kind"] == "basic"].mean()), 4)
    assert summary["extended"]["realized_accuracy"] == round(float(passed[df["kind"] == "extended"].mean()), 4)
    for cid in (1, 10, 26, 27, 28, 29, 30):
        assert "realized_accuracy" in summary["per_command"][str(cid)]
    executed = df[df["sim_status"].notna()]
    assert executed["realized_verdict"].isin(["correct", "incorrect"]).all()
    assert executed["realized_reason"].notna().all()
    html = write_report([out], tmp_path / "rep").read_text()
    assert "realized accuracy (1-25)" in html
    # contact agreement beside both chance levels (issues 8, 21), the per-command means of the run's records
    assert "<th>contact agreement</th><th>all feet down</th><th>best constant per foot</th><th>kappa</th>" in html
    cl = summary["per_command"]["1"]["closed_loop"]
    assert cl["best_constant_agreement"] >= cl["chance_agreement"]
    cells = (f'<td class="num">{cl["contact_agreement"]}</td><td class="num">{cl["chance_agreement"]}</td>'
             f'<td class="num">{cl["best_constant_agreement"]}</td>')
    assert cells in html
    for cid, text in paper.OBSERVED.items():
        assert html.count(f"<td>{text}</td>") == 5, cid  # one row per trial, the paper's motion beside each
