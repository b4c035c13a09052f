"""`saytap-eval simulate` with a policy file of the shipped format (random weights, made here)."""

import json

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("mujoco")

from handwritten.answers import CORRECT_OURS, TROT  # noqa: E402
from saytap_eval.cli import main  # noqa: E402
from saytap_eval.sim.policy import HIDDEN, build_mlp  # noqa: E402


@pytest.fixture
def policy_file(tmp_path):
    torch.manual_seed(0)
    mlp = build_mlp()
    for p in mlp.parameters():
        p.data.mul_(0.01)  # near-zero actions: holds the default pose
    path = tmp_path / "policy.pt"
    torch.save({"mlp": mlp.state_dict(), "hidden": list(HIDDEN), "meta": {"iterations": 0}}, path)
    return str(path)


def test_simulate_template_json(tmp_path, policy_file, capsys):
    tpl = tmp_path / "trot.txt"
    tpl.write_text("\n".join(TROT))
    plot = tmp_path / "fig6.png"
    code = main(["simulate", "--template", str(tpl), "--velocity", "0.5", "--seconds", "1.5", "--json",
                 "--policy", policy_file, "--plot", str(plot)])
    out = json.loads(capsys.readouterr().out)
    for key in ("contact_agreement", "contact_agreement_per_foot", "mean_vx", "vx_error", "fell", "status"):
        assert key in out
    assert set(out["contact_agreement_per_foot"]) == {"FL", "FR", "RL", "RR"}
    assert out["velocity"] == 0.5 and code in (0, 1) and plot.stat().st_size > 5000


def test_simulate_response_file_in_any_interface(tmp_path, policy_file, capsys):
    ans = tmp_path / "a.txt"
    ans.write_text(CORRECT_OURS[23])
    assert main(["simulate", "--response-file", str(ans), "--seconds", "1", "--policy", policy_file]) in (0, 1)
    assert "contact" in capsys.readouterr().out
    ans.write_text("Output: 0.5\nGait: BOUND")
    assert main(["simulate", "--response-file", str(ans), "--interface", "gait", "--seconds", "1", "--json",
                 "--policy", policy_file]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["velocity"] == 0.5


def test_odd_templates_never_crash(tmp_path, policy_file, capsys):
    for rows in (["1"] * 4, ["0" * 200] * 4, ["10" * 100] * 4):
        tpl = tmp_path / "odd.txt"
        tpl.write_text("\n".join(rows))
        assert main(["simulate", "--template", str(tpl), "--seconds", "1", "--json", "--policy", policy_file]) in (0, 1)
        assert json.loads(capsys.readouterr().out)["status"] in ("ok", "fell", "unstable")


def test_simulate_bad_input_exits_2(tmp_path, policy_file, capsys):
    assert main(["simulate", "--template", str(tmp_path / "none.txt"), "--policy", policy_file]) == 2
    bad = tmp_path / "bad.txt"
    bad.write_text("FL: 1102\nFR: 11")
    assert main(["simulate", "--template", str(bad), "--policy", policy_file]) == 2
    assert "not a template" in capsys.readouterr().err
