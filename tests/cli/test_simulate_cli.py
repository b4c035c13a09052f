"""`saytap-eval simulate` with a policy file of the shipped format (random weights, made here)."""

import json

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("mujoco")

from handwritten.answers import CORRECT_OURS, TROT  # noqa: E402
from saytap_eval.cli.main import main  # noqa: E402
from saytap_eval.sim.controllers.policy import HIDDEN, build_mlp  # noqa: E402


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


def _folder(tmp_path, rows_by_name):
    d = tmp_path / "templates"
    d.mkdir()
    for name, rows in rows_by_name.items():
        (d / name).write_text("\n".join(rows))
    return d


def test_simulate_folder_runs_in_one_batch_one_json_line_per_file(tmp_path, policy_file, capsys):
    from handwritten.answers import BOUND, STAND

    d = _folder(tmp_path, {"a_trot.txt": TROT, "b_bound.txt": BOUND, "c_stand.txt": STAND})
    code = main(["simulate", "--template", str(d), "--seconds", "1", "--json", "--policy", policy_file])
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert code in (0, 1) and [x["file"].split("/")[-1] for x in lines] == ["a_trot.txt", "b_bound.txt", "c_stand.txt"]
    for x in lines:
        for key in ("contact_kappa", "stance_recall", "swing_recall", "stance_recall_per_foot", "chance_agreement",
                    "fall_time_s", "heading_drift_deg", "lateral_drift_m", "steps", "horizon_steps", "dynamics"):
            assert key in x, key
        assert x["horizon_steps"] == 50 and x["dynamics"] == "nominal"
    assert lines[2]["contact_kappa"] is None and lines[2]["chance_agreement"] == 1.0  # a stand has no timing
    assert lines[0]["chance_agreement"] == pytest.approx(34 / 52, abs=0.02)
    # the batch gives each template the numbers it gets alone (initial noise is seeded per template)
    assert main(["simulate", "--template", str(d / "b_bound.txt"), "--seconds", "1", "--json",
                 "--policy", policy_file]) in (0, 1)
    alone = json.loads(capsys.readouterr().out)
    assert alone == lines[1]


def test_simulate_several_files_and_answer_folders(tmp_path, policy_file, capsys):
    from handwritten.answers import CORRECT_OURS

    d = _folder(tmp_path, {"1.txt": [CORRECT_OURS[10]], "2.txt": [CORRECT_OURS[1]]})
    assert main(["simulate", "--response-file", str(d), "--seconds", "1", "--json", "--policy", policy_file]) in (0, 1)
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [x["velocity"] for x in lines] == [0.5, 0.0]
    tpl = tmp_path / "t.txt"
    tpl.write_text("\n".join(TROT))
    assert main(["simulate", "--template", str(tpl), str(d / "1.txt"), "--seconds", "1", "--policy", policy_file]) in (0, 1)
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and "agreement" in out[0] and "chance" in out[0]


def test_simulate_folder_with_a_bad_file_exits_2_naming_it(tmp_path, policy_file, capsys):
    d = _folder(tmp_path, {"good.txt": TROT, "bad.txt": ["FL: 1102"]})
    assert main(["simulate", "--template", str(d), "--seconds", "1", "--policy", policy_file]) == 2
    assert "bad.txt" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["simulate", "--template", str(empty), "--policy", policy_file]) == 2
    assert main(["simulate", "--template", str(d / "good.txt"), str(d / "good.txt"), "--plot", "x.png",
                 "--policy", policy_file]) == 2


def test_dynamics_list_and_bad_names(tmp_path, policy_file, capsys, monkeypatch):
    assert main(["simulate", "--dynamics", "list"]) == 0
    out = capsys.readouterr().out
    for name in ("nominal", "damped", "slippery", "payload", "push", "menagerie"):
        assert name in out
    assert "source:" in out
    tpl = tmp_path / "t.txt"
    tpl.write_text("\n".join(TROT))
    assert main(["simulate", "--template", str(tpl), "--dynamics", "icy", "--policy", policy_file]) == 2
    assert "nominal, damped" in capsys.readouterr().err
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    for argv in (["simulate", "--template", str(tpl)], ["bench-controller"]):
        assert main(argv + ["--dynamics", "menagerie", "--policy", policy_file, "--seconds", "1"]) == 2
        err = capsys.readouterr().err
        assert "MENAGERIE_ROOT" in err and len(err.strip().splitlines()) == 1


def test_menagerie_root_without_the_model_exits_2(tmp_path, policy_file, capsys, monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path / "nowhere"))
    tpl = tmp_path / "t.txt"
    tpl.write_text("\n".join(TROT))
    assert main(["simulate", "--template", str(tpl), "--dynamics", "menagerie", "--seconds", "1",
                 "--policy", policy_file]) == 2
    assert "unitree_a1/scene.xml does not exist" in capsys.readouterr().err


def test_simulate_with_a_preset(tmp_path, policy_file, capsys):
    tpl = tmp_path / "t.txt"
    tpl.write_text("\n".join(TROT))
    assert main(["simulate", "--template", str(tpl), "--dynamics", "damped", "--seconds", "1", "--json",
                 "--policy", policy_file]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["dynamics"] == "damped"


@pytest.mark.parametrize("argv", [["bench-controller", "--seconds", "nan"], ["bench-controller", "--seconds", "1e8"],
                                  ["bench-controller", "--seeds", "0"], ["train", "--envs", "0"],
                                  ["train", "--iterations", "-3"], ["train", "--max-minutes", "inf"]])
def test_bench_and_train_numbers_are_checked_before_any_work(argv, capsys, tmp_path):
    from saytap_eval.cli.main import main

    assert main(argv + (["--out", str(tmp_path / "t")] if argv[0] == "train" else [])) == 2
    err = capsys.readouterr().err
    assert argv[1] in err and "Traceback" not in err
    assert not (tmp_path / "t").exists()


@pytest.mark.parametrize("content,needle", [(b"\xff\xfe1111", "not UTF-8"), (b"1" * (2 << 20), "bytes, over")])
def test_simulate_refuses_unreadable_input_files_in_one_line(tmp_path, capsys, content, needle):
    bad = tmp_path / "t.txt"
    bad.write_bytes(content)
    assert main(["simulate", "--template", str(bad), "--seconds", "0.1"]) == 2
    err = capsys.readouterr().err
    assert needle in err and str(bad) in err and "Traceback" not in err
