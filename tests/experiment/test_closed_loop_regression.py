"""CI closed-loop regression (issue 21): a seeded handful of accepted recorded templates, run for 3 s
with the default controller, must give the realized verdicts and contact agreement recorded in
tests/baselines/closed_loop.json (written by tests/baselines/closed_loop_regression.py)."""

import json
import sys
from pathlib import Path

import pytest

from saytap_eval.paths import policy_dir

sys.path.insert(0, str(Path(__file__).parents[1] / "baselines"))
import closed_loop_regression as CL  # noqa: E402

pytestmark = pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller in policy/")

HINT = ("rewrite it with `.venv/bin/python tests/baselines/closed_loop_regression.py` only if the change is meant, "
        "and say why in the commit")


def test_the_baseline_holds_a_handful_of_accepted_templates_of_every_interface():
    base = json.loads(CL.BASELINE.read_text())
    cases = base["cases"]
    assert len(cases) == CL.CASES and base["seconds"] == CL.SECONDS
    assert {c["interface"] for c in cases} == {"ours", "gait", "sinusoid", "phase"}
    assert all(c["verdict"] == "correct" for c in cases)
    assert {c["realized_verdict"] for c in cases} == {"correct", "incorrect"}  # both outcomes are guarded


def test_recorded_templates_run_in_the_closed_loop_as_in_the_baseline():
    pytest.importorskip("mujoco")
    base = json.loads(CL.BASELINE.read_text())
    by_key = {x["key"]: x for x in CL.recorded_answers()}
    lines = [by_key[c["key"]] for c in base["cases"]]
    now = CL.run_cases(lines, seconds=base["seconds"])
    problems = []
    for old, new in zip(base["cases"], now):
        name = f"{old['interface']}:{old['command']}:{old['trial']}"
        if new["verdict"] != "correct" or new["template"] != old["template"]:
            problems.append(f"{name}: the template verdict is now {new['verdict']} ({new['template']}); "
                            "the judge or the parser moved")
        if new["realized_verdict"] != old["realized_verdict"]:
            problems.append(f"{name}: realized {old['realized_verdict']} -> {new['realized_verdict']}: "
                            f"{new['realized_reason']}")
        if abs(new["contact_agreement"] - old["contact_agreement"]) > base["agreement_tolerance"]:
            problems.append(f"{name}: contact agreement {old['contact_agreement']} -> {new['contact_agreement']}")
        if new["fell"] != old["fell"]:
            problems.append(f"{name}: fell {old['fell']} -> {new['fell']}")
    assert not problems, "closed loop drifted from tests/baselines/closed_loop.json:\n" + "\n".join(problems) + \
        "\n" + HINT
