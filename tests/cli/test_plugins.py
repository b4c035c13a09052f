"""A plugin installed from another package (a dist-info on sys.path) is listed and runs end to end."""

import json
import sys
import textwrap

import pytest

from saytap_eval import registry as plugins
from saytap_eval.cli.main import main

PLUGIN = '''
"""A tiny interface from another package: the model names "trot" or "stand" (hand-written test plugin)."""
from dataclasses import dataclass
from pathlib import Path

from saytap_eval.language.checkers import ok
from saytap_eval.harness.providers import ChatRequest, Completion, Provider, ProviderSpec
from saytap_eval.language.interfaces import Interface
from saytap_eval.language.parsing import ParseResult, with_velocity
from saytap_eval.language.template import Template

TROT = ["11111111111111111000000000", "00000000011111111111111111",
        "00000000011111111111111111", "11111111111111111000000000"]
STAND = ["1" * 26] * 4


def parse(text):
    words = [w for w in ("trot", "stand") if w in text.lower()]
    if not words:
        return ParseResult(error="no 'trot' or 'stand' in the answer")
    return with_velocity(text, {"word": words[0]})


def build(result, seed=0):
    return Template.from_rows(TROT if result.fields["word"] == "trot" else STAND, result.velocity)


INTERFACE = Interface(name="toy", title="Toy (trot or stand)", prompt="toy.j2", parse=parse, build=build,
                      fields={"velocities": [-1.0, -0.5, 0.0, 0.5, 1.0]},
                      prompt_dir=str(Path(__file__).parent / "prompts"))


def always(template, **params):
    return ok("the toy checker accepts everything")


class ToyProvider(Provider):
    name = "toyfake"

    def complete(self, request: ChatRequest) -> Completion:
        word, v = ("stand", 0.0) if request.metadata["command"] == 1 else ("trot", 0.5)
        return Completion(f"Output: {v}\\nGait: {word}", usage={"prompt_tokens": 50, "completion_tokens": 5})


@dataclass(frozen=True)
class ToyOptions:
    pass


PROVIDER = ProviderSpec(name="toyfake", options=ToyOptions, make=lambda name, opts: ToyProvider(), live=False)
'''

PROMPT = '''You pick a gait for a robot dog.

{% include "_gait_definitions.j2" %}

Answer "Output: <velocity>" (one of [{{ velocities | join(", ") }}]) and then "Gait: trot" or "Gait: stand".

Examples:
Input: Trot slowly
Output: 0.5
Gait: trot

Input: {{ command }}
'''

ENTRY_POINTS = '''[saytap_eval.interfaces]
toy = saytap_toy:INTERFACE

[saytap_eval.checkers]
toy_always = saytap_toy:always

[saytap_eval.providers]
toyfake = saytap_toy:PROVIDER
'''


@pytest.fixture
def toy_plugin(tmp_path, monkeypatch):
    site = tmp_path / "site"
    pkg = site / "saytap_toy"
    (pkg / "prompts").mkdir(parents=True)
    (pkg / "__init__.py").write_text(textwrap.dedent(PLUGIN))
    (pkg / "prompts" / "toy.j2").write_text(PROMPT)
    info = site / "saytap_toy-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: saytap-toy\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)
    plugins.reset()
    monkeypatch.syspath_prepend(str(site))
    yield site
    plugins.reset()
    sys.modules.pop("saytap_toy", None)


def test_the_plugin_is_listed_with_where_it_came_from(toy_plugin, capsys):
    assert main(["interfaces"]) == 0
    out = capsys.readouterr().out
    assert "toy" in out and "plugin saytap-toy 0.1" in out
    assert "checker toy_always" in out and "provider toyfake" in out
    from saytap_eval.language import interfaces

    assert interfaces.names()[-1] == "toy"  # plugins come after the built-ins, whose order is kept


def test_the_plugin_renders_its_prompt_and_judges_answers(toy_plugin, tmp_path, capsys):
    assert main(["prompt", "--interface", "toy", "--command", "10"]) == 0
    prompt = capsys.readouterr().out
    assert "Gait definitions" in prompt and prompt.rstrip().endswith("Input: Trot forward slowly")
    right, wrong = tmp_path / "right.txt", tmp_path / "wrong.txt"
    right.write_text("Output: 0.5\nGait: trot")
    wrong.write_text("Output: 0.5\nGait: stand")
    assert main(["check", "--interface", "toy", "--command", "10", str(right)]) == 0
    assert main(["check", "--interface", "toy", "--command", "10", str(wrong)]) == 1
    from saytap_eval.language.checkers import names, run_checker

    assert "toy_always" in names() and run_checker("toy_always", None).correct


def test_the_plugin_runs_a_whole_experiment_with_its_own_provider(toy_plugin, tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--interface", "toy", "--model", "toyfake/any", "--commands", "1,10,11", "--trials", "2",
                 "--no-sim", "--no-report", "--quiet", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    e = summary["interfaces"]["toy"]
    assert e["per_command"]["1"]["accuracy"] == 1.0 and e["per_command"]["10"]["accuracy"] == 1.0
    assert e["per_command"]["11"]["accuracy"] == 0.0  # a trot is not a pace
    assert e["basic"]["pass_all_k"] == 0.6667 and e["tokens"] == {"input": 300, "output": 30}
    from saytap_eval.report import write_report

    page = write_report([out], tmp_path / "report")  # colours come from the registry: nothing per interface
    from saytap_eval.report.figures import COLORS, PALETTE

    assert COLORS["toy"] in PALETTE and COLORS["toy"] not in [COLORS[i] for i in ("ours", "gait", "sinusoid", "phase")]
    assert "toy" in page.read_text()


def test_a_broken_plugin_is_named_in_one_line(tmp_path, monkeypatch, capsys):
    site = tmp_path / "site"
    info = site / "saytap_broken-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: saytap-broken\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[saytap_eval.interfaces]\nbroken = saytap_no_such_module:INTERFACE\n")
    plugins.reset()
    monkeypatch.syspath_prepend(str(site))
    try:
        assert main(["interfaces"]) == 3
        err = capsys.readouterr().err
        assert "plugin 'broken'" in err and "saytap-broken 0.1" in err and "Traceback" not in err
    finally:
        plugins.reset()
