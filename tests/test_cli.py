import json

import pytest

from handwritten.answers import CORRECT_OURS, PACE, ours
from saytap_eval.cli import main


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
