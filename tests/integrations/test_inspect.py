"""The SayTap inspect_ai tasks (issue 25), run with inspect's built-in mock model, and their logs
imported into run folders that the report reads.

inspect's mock model counts the tokens of a default answer with tiktoken, whose encoding is a
download; these machines reach no host but the package registries, so the tests give the mock
model's token estimate a local stand-in (``_offline_tokens``), nothing else of inspect is changed.
"""

import importlib.util
import subprocess
import sys

import pytest

from saytap_eval.cli.main import main
from saytap_eval.language.commands import all_commands
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.report import write_report
from saytap_eval.report.load import load_run
from saytap_eval.runs.folder import read_config

inspect_ai = pytest.importorskip("inspect_ai")

from inspect_ai import eval as inspect_eval  # noqa: E402
from inspect_ai.model import ModelOutput, ModelUsage, get_model  # noqa: E402

from handwritten.answers import CORRECT_OURS  # noqa: E402

OFFLINE_TOKENS = "import inspect_ai.model._model as m; m.count_text_tokens = lambda text: max(1, len(text) // 4)"


@pytest.fixture
def _offline_tokens(monkeypatch):
    import inspect_ai.model._model as m

    monkeypatch.setattr(m, "count_text_tokens", lambda text: max(1, len(text) // 4))


def _command_of(prompt: str) -> int:
    """The command a rendered prompt asks for: its text is the last command text in the prompt."""
    return max(all_commands(), key=lambda c: (prompt.rfind(c.text), len(c.text))).id


def _answers(wrong: set[int]):
    """A mock model that gives the hand-written correct SayTap answer, except for ``wrong`` commands."""
    def answer(input, tools, tool_choice, config):
        cid = _command_of(input[-1].text)
        out = ModelOutput.from_content(model="mockllm/model", content="I cannot" if cid in wrong else CORRECT_OURS[cid])
        out.usage = ModelUsage(input_tokens=700, output_tokens=60, total_tokens=760)
        return out
    return answer


def test_one_task_per_interface_registered_through_the_entry_point():
    from importlib.metadata import entry_points

    eps = [ep for ep in entry_points(group="inspect_ai") if ep.name == "saytap_eval"]
    assert [ep.value for ep in eps] == ["saytap_eval.integrations.inspect_tasks"]
    from saytap_eval.integrations.inspect_tasks import TASKS, saytap_task

    assert set(TASKS) == set(interface_names())
    task = saytap_task("gait", commands="1,7", closed_loop=True)
    assert [s.id for s in task.dataset] == [1, 7]
    from saytap_eval.language.prompts import render

    assert task.dataset[0].input == render("gait", "Stand still")
    assert task.config.response_schema is None
    schema = saytap_task("ours", commands="basic", structured=True).config.response_schema
    assert schema.name == "saytap_ours" and {"velocity", "FL", "RR"} <= set(schema.json_schema.properties)


def test_the_default_mock_answer_is_a_noanswer_and_its_log_imports(tmp_path, _offline_tokens):
    logs = inspect_eval("saytap_eval/ours", model="mockllm/model", epochs=2, task_args={"commands": "1,7"},
                        log_dir=str(tmp_path / "logs"), display="none")
    log = logs[0]
    assert log.status == "success" and len(log.samples) == 4
    for s in log.samples:
        score = s.scores["saytap_checker"]
        assert score.value == "I" and score.metadata["verdict"] == "noanswer"
        assert "no foot rows" in score.explanation  # the parser's own reason
    out = tmp_path / "run"
    assert main(["import-inspect", log.location, "--out", str(out), "--no-sim", "--no-report", "--quiet"]) == 0
    run = load_run(out)
    e = run.summary["interfaces"]["ours"]["basic"]
    assert e["trials"] == 4 and e["accuracy"] == 0.0 and e["noanswer_rate"] == 1.0
    assert read_config(out)["identity"]["model"] == "inspect/mockllm/model"
    assert read_config(out)["provider"]["inspect_log"] == log.location
    assert (write_report([out], tmp_path / "report")).is_file()


def test_checker_and_closed_loop_scorers_and_the_imported_run_agree(tmp_path, _offline_tokens, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = get_model("mockllm/model", custom_outputs=_answers(wrong={7}))
    log = inspect_eval("saytap_eval/ours", model=model, epochs=2,
                       task_args={"commands": "1,7,10", "closed_loop": True, "sim_seconds": 2},
                       log_dir=str(tmp_path / "logs"), display="none")[0]
    assert log.status == "success"
    by = {(s.id, s.epoch): s.scores for s in log.samples}
    assert by[(1, 1)]["saytap_checker"].value == "C" and by[(7, 1)]["saytap_checker"].value == "I"
    assert by[(10, 2)]["saytap_checker"].explanation.startswith("trot")
    walked = by[(10, 1)]["saytap_closed_loop"]
    assert walked.metadata["executed"] and walked.metadata["realized_verdict"] in ("correct", "incorrect")
    assert {"fell", "contact_agreement", "contact_kappa"} <= set(walked.metadata)
    assert by[(7, 1)]["saytap_closed_loop"].metadata["executed"] is False
    metrics = {m.name: m.metrics for m in log.results.scores}
    assert metrics["saytap_checker"]["accuracy"].value == pytest.approx(4 / 6)

    out = tmp_path / "run"
    assert main(["import-inspect", log.location, "--out", str(out), "--sim-seconds", "2", "--no-reference",
                 "--quiet"]) == 0
    run = load_run(out)
    e = run.summary["interfaces"]["ours"]
    assert e["basic"]["accuracy"] == pytest.approx(4 / 6, abs=1e-4)
    assert e["closed_loop"]["all"]["executed"] == 4
    # the same verdicts per trial, and the run's realized verdict is the closed-loop scorer's
    for r in run.records:
        s = by[(r["command"], r["trial"] + 1)]
        assert (r["verdict"] == "correct") == (s["saytap_checker"].value == "C")
        if r.get("sim"):
            assert r["sim"]["realized_verdict"] == s["saytap_closed_loop"].metadata["realized_verdict"]
    assert (tmp_path / "reports" / "run" / "index.html").is_file()  # ./reports/<run>, as `run` writes it


def test_inspect_eval_command_line_runs_a_saytap_task(tmp_path):
    """``inspect eval saytap_eval/<interface>`` end to end (the entry point, -T and --epochs)."""
    code = f"{OFFLINE_TOKENS}; import sys; from inspect_ai._cli.main import main; sys.argv[0] = 'inspect'; main()"
    proc = subprocess.run([sys.executable, "-c", code, "eval", "saytap_eval/gait", "--model", "mockllm/model",
                           "--epochs", "2", "-T", "commands=1,7", "--log-dir", str(tmp_path / "logs"),
                           "--display", "none", "--temperature", "0.5"],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    logs = list((tmp_path / "logs").glob("*.eval"))
    assert len(logs) == 1
    out = tmp_path / "run"
    assert main(["import-inspect", str(logs[0]), "--out", str(out), "--no-sim", "--no-report", "--quiet"]) == 0
    ident = read_config(out)["identity"]
    assert ident["interfaces"] == ["gait"] and ident["commands"] == [1, 7] and ident["trials"] == 2
    assert ident["temperature"] == 0.5


def test_import_refuses_what_is_not_a_saytap_log(tmp_path, capsys):
    junk = tmp_path / "junk.eval"
    junk.write_bytes(b"not a zip")
    assert main(["import-inspect", str(junk), "--out", str(tmp_path / "a")]) == 2
    assert "not a readable inspect log" in capsys.readouterr().err
    assert main(["import-inspect", str(tmp_path / "missing.eval"), "--out", str(tmp_path / "b")]) == 2
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_import_without_inspect_names_the_extra(tmp_path, capsys, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "inspect_ai" else real(name, *a))
    log = tmp_path / "x.eval"
    log.write_bytes(b"")
    assert main(["import-inspect", str(log), "--out", str(tmp_path / "out")]) == 3
    assert "pip install 'saytap-eval[inspect]'" in capsys.readouterr().err
