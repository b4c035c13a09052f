"""Structured output: schemas as response_format, JSON answers read and labelled, keys apart (issue 12)."""

import json
from dataclasses import replace

import pytest

from fakes import ScriptedServer, chat_body
from saytap_eval.harness.openai_provider import OpenAIProvider
from saytap_eval.harness.providers import ChatRequest, Completion, Provider
from saytap_eval.harness.run import sample_all
from saytap_eval.language import interfaces
from saytap_eval.language.commands import get_command
from saytap_eval.language.judge import evaluate
from saytap_eval.language.structured import extract_json, response_format, validate, wire_format
from saytap_eval.runs.config import default_config
from saytap_eval.runs.summary import scores_frame, summarize

FEET = ("FL", "FR", "RL", "RR")


def example_json(name: str) -> tuple[int, dict]:
    """The interface's first prompt example ("Trot slowly", command 10) in its JSON form."""
    ex = interfaces.get_interface(name).fields["examples"][0]
    if name == "ours":
        return 10, {"velocity": ex["velocity"], **ex["rows"]}
    if name == "gait":
        return 10, {"velocity": ex["velocity"], "gait": ex["gait"]}
    keys = ("a", "b", "c") if name == "sinusoid" else ("frequency_hz", "offset", "duty")
    return 10, {"velocity": ex["velocity"],
                **{f: dict(zip(keys, map(float, ex["params"][f].split()))) for f in FEET}}


BUILTIN = ("ours", "gait", "sinusoid", "phase")


@pytest.mark.parametrize("name", BUILTIN)
def test_every_builtin_has_a_strict_schema_its_examples_satisfy(name):
    rf = response_format(interfaces.get_interface(name))
    assert rf["type"] == "json_schema" and rf["json_schema"]["strict"] is True
    assert rf["json_schema"]["name"] == f"saytap_{name}"
    schema = rf["json_schema"]["schema"]
    assert schema["additionalProperties"] is False and set(schema["required"]) == set(schema["properties"])
    assert validate(example_json(name)[1], schema) == []


@pytest.mark.parametrize("name", BUILTIN)
def test_json_answers_round_trip_and_say_how_they_were_read(name):
    cid, obj = example_json(name)
    cmd = get_command(cid)
    exact = evaluate(name, cmd, json.dumps(obj))
    assert exact.verdict == "correct" and exact.answer_format == "schema_valid", exact.reason
    fenced = evaluate(name, cmd, "Here you go:\n```json\n" + json.dumps(obj, indent=2) + "\n```")
    assert fenced.verdict == "correct" and fenced.answer_format == "repaired"
    assert fenced.template == exact.template
    slipped = dict(obj, velocity=str(obj["velocity"]))  # a number written as a string
    assert evaluate(name, cmd, json.dumps(slipped)).answer_format == "repaired"
    assert evaluate(name, cmd, json.dumps(obj)[:-1] + ",}").answer_format == "repaired"  # trailing comma
    assert evaluate(name, cmd, "I cannot answer that.").answer_format == "unreadable"


def test_free_text_answers_are_labelled_free_text():
    ev = evaluate("ours", get_command(10), "Output: 0.5\n" + "\n".join(
        f"{f}: {r}" for f, r in interfaces.get_interface("ours").fields["examples"][0]["rows"].items()))
    assert ev.verdict == "correct" and ev.answer_format == "free_text"
    assert ev.as_record()["answer_format"] == "free_text"


def test_json_that_breaks_the_schema_is_a_noanswer_with_the_reason():
    ev = evaluate("ours", get_command(10), json.dumps({"velocity": 0.5, "FL": "1100", "FR": "0011", "RL": "0011"}))
    assert ev.verdict == "noanswer" and ev.answer_format == "unreadable"
    assert "does not match the schema" in ev.reason and "missing 'RR'" in ev.reason
    ev = evaluate("phase", get_command(10), json.dumps(
        {"velocity": 0.5, **{f: {"frequency_hz": 2, "offset": 1.5, "duty": 0.5} for f in FEET}}))
    assert ev.verdict == "noanswer" and "offset" in ev.reason


def test_extract_json_finds_and_mends():
    assert extract_json('{"a": 1}') == ({"a": 1}, False)
    assert extract_json("text {'a': 1} more") == ({"a": 1}, True)
    assert extract_json("no json here") == (None, False)
    assert extract_json('{"a": "}"} tail') == ({"a": "}"}, True)


def test_the_schema_is_part_of_the_recording_key_only_when_sent():
    rf = response_format(interfaces.get_interface("ours"))
    free = ChatRequest("m", "p", 0.5, 256, seed=1, trial=0)
    structured = replace(free, response_format=rf)
    assert "response_format" not in free.canonical() and structured.canonical()["response_format"] == rf
    assert free.key() != structured.key()


def test_openai_provider_sends_the_schema_in_each_servers_form():
    rf = response_format(interfaces.get_interface("gait"))
    req = ChatRequest("m", "p", 0.5, 64, seed=1, trial=0, response_format=rf)
    with ScriptedServer([(200, {}, chat_body('{"velocity": 0.5, "gait": "TROT"}'))]) as srv:
        p = OpenAIProvider("m", base_url=srv.url, api_key_env=None)
        p.complete(req)
        p.response_format_style = "json_object"  # what the local provider sets for llama-cpp-python
        p.complete(req)
        p.close()
    assert srv.requests[0]["response_format"] == rf
    assert srv.requests[1]["response_format"] == {"type": "json_object", "schema": rf["json_schema"]["schema"]}
    assert wire_format(rf, "openai") is rf


class JsonProvider(Provider):
    """Answers the gait interface in JSON when asked for a schema, else in free text (hand-written)."""

    name = "json-fake"

    def __init__(self):
        self.requests = []

    def complete(self, request: ChatRequest) -> Completion:
        self.requests.append(request)
        if request.response_format is None:
            return Completion("Output: 0.5\nGait: TROT", usage={"prompt_tokens": 100, "completion_tokens": 9})
        text = '{"velocity": 0.5, "gait": "TROT"}' if request.trial % 2 == 0 else "Sorry, no JSON today."
        return Completion(text, usage={"prompt_tokens": 100, "completion_tokens": 12})


def test_a_structured_run_records_the_form_and_the_summary_compares(tmp_path):
    cfg = replace(default_config(), interfaces=("gait",), commands=(10,), trials=4, simulate=False)
    prov = JsonProvider()
    free = sample_all(cfg, tmp_path / "free", prov)
    structured = sample_all(replace(cfg, structured=True), tmp_path / "structured", prov)
    assert all(r["structured"] is False and r["answer_format"] == "free_text" for r in free)
    assert sorted(r["answer_format"] for r in structured) == ["schema_valid"] * 2 + ["unreadable"] * 2
    assert {r.response_format is not None for r in prov.requests} == {False, True}
    e = summarize(scores_frame(free + structured))["interfaces"]["gait"]
    assert e["noanswer_rate_free"] == 0.0 and e["noanswer_rate_structured"] == 0.5


def _fake_set(cwd, name="fake-json"):
    """A user recording set from JsonProvider: free answers for ours and gait, structured ones for gait only."""
    from saytap_eval.harness.recordings import RecordingWriter
    from saytap_eval.paths import recordings_dir

    rec = RecordingWriter(recordings_dir() / name, {"model": name, "provider": "json-fake"})
    cfg = replace(default_config(), interfaces=("ours", "gait"), commands=(10, 11), trials=2, simulate=False)
    sample_all(cfg, cwd / "live-free", JsonProvider(), recorder=rec)
    sample_all(replace(cfg, interfaces=("gait",), structured=True), cwd / "live-structured", JsonProvider(), recorder=rec)
    rec.close()
    return ["--model", f"replay/{name}", "--commands", "10,11", "--trials", "2", "--no-sim", "--quiet"]


def test_replaying_all_interfaces_takes_those_the_set_has_recorded_in_each_format(tmp_path, monkeypatch, capsys):
    from saytap_eval.cli.main import main

    monkeypatch.chdir(tmp_path)
    args = _fake_set(tmp_path) + ["--no-report", "--interface", "all"]
    assert main(["run", *args, "--out", "free"]) == 0
    assert "no recorded answers for interface sinusoid, phase; replaying ours, gait" in capsys.readouterr().err
    assert list(json.loads((tmp_path / "free" / "summary.json").read_text())["interfaces"]) == ["ours", "gait"]
    assert main(["run", *args, "--structured", "--out", "structured"]) == 0
    assert "no recorded structured answers for interface ours, sinusoid, phase; replaying gait" in capsys.readouterr().err
    assert list(json.loads((tmp_path / "structured" / "summary.json").read_text())["interfaces"]) == ["gait"]


def test_answer_format_both_makes_two_runs_and_one_paired_report(tmp_path, monkeypatch, capsys):
    from saytap_eval.cli.main import main

    monkeypatch.chdir(tmp_path)
    args = _fake_set(tmp_path) + ["--interface", "gait", "--answer-format", "both"]
    assert main(["run", *args, "--out", "r"]) == 0
    free, structured = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("r", "r-structured"))
    assert free["interfaces"]["gait"]["noanswer_rate_free"] == 0.0
    assert structured["interfaces"]["gait"]["noanswer_rate_structured"] == 0.5  # odd trials answer without JSON
    page = next((tmp_path / "reports").glob("*/index.html")).read_text()
    assert "(replayed)" in page and "(replayed, structured)" in page and "McNemar" in page
    assert main(["run", *args, "--out", "r"]) == 2  # the folders exist: nothing is overwritten
    assert main(["run", *args, "--out", "s", "--write-baseline", "b.json"]) == 2
    assert "its own --baseline" in capsys.readouterr().err
