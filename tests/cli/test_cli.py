import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

from handwritten.answers import CORRECT_OURS, PACE, ours
from saytap_eval.cli.main import main


@pytest.fixture
def answer(tmp_path):
    def write(text):
        p = tmp_path / "answer.txt"
        p.write_text(text)
        return str(p)
    return write


def test_check_correct_exits_0_and_prints_json(answer, capsys):
    assert main(["check", "--command", "10", answer(CORRECT_OURS[10]), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"command", "interface", "velocity", "template", "verdict", "reason"}
    assert out["verdict"] == "correct" and out["velocity"] == 0.5 and len(out["template"]) == 4


def test_check_incorrect_exits_1_with_reason(answer, capsys):
    assert main(["check", "--command", "10", answer(ours(0.5, PACE))]) == 1
    out = capsys.readouterr().out
    assert "incorrect" in out and "diagonal" in out


def test_check_unparseable_is_a_verdict_not_a_traceback(answer, capsys):
    assert main(["check", "--command", "10", answer("no idea"), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["verdict"] == "noanswer"


def test_check_usage_errors_exit_2(answer, tmp_path, capsys):
    assert main(["check", "--command", "99", answer("x")]) == 2
    assert "unknown command id 99" in capsys.readouterr().err
    assert main(["check", "--command", "1", str(tmp_path / "missing.txt")]) == 2
    with pytest.raises(SystemExit) as exc:
        main(["check", "--command", "1", "--interface", "bogus", answer("x")])
    assert exc.value.code == 2


def test_prompt_and_commands_listing(capsys):
    assert main(["prompt", "--interface", "gait", "--command", "7"]) == 0
    assert capsys.readouterr().out.rstrip().endswith("Input: Trot in place")
    assert main(["commands"]) == 0
    out = capsys.readouterr().out
    assert "Go catch that squirrel on the tree" in out and "bound_then_pace" in out


def test_importing_the_api_loads_neither_mujoco_nor_torch():
    code = ("import sys; from saytap_eval import run_experiment, load_run, RunConfig; "
            "assert not {'mujoco', 'torch'} & set(sys.modules), sorted({'mujoco', 'torch'} & set(sys.modules))")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_nothing_imports_a_top_level_checkers_package():
    # The wheel ships the checkers as saytap_eval.language.checkers only; `import checkers` works in a checkout
    # by accident (the folder is on sys.path) and would fail once installed.
    root = Path(__file__).parents[2]
    offenders = []
    for path in [*root.glob("saytap_eval/**/*.py"), *root.glob("checkers/*.py"), *root.glob("tests/**/*.py"),
                 *root.glob("bench/*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
            if any(n == "checkers" or n.startswith("checkers.") for n in names):
                offenders.append(str(path.relative_to(root)))
    assert not offenders, offenders
