"""bench/mpc_flights.py: it refuses what is not a run folder, and its table counts falls by flight."""

import sys

import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("mpc_flights")


def test_a_folder_that_is_no_run_exits_2_before_any_simulation(mod, monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(sys, "argv", ["mpc_flights.py", str(tmp_path), "--set", "m8=max_flight=8"])
    monkeypatch.setattr(mod, "walk", lambda *a, **k: pytest.fail("walked after a bad folder"))
    with pytest.raises(SystemExit) as exc:
        mod.main()
    assert exc.value.code == 2 and "is not a run folder" in capsys.readouterr().err


def test_a_bad_setting_exits_2(mod, monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(sys, "argv", ["mpc_flights.py", str(tmp_path), "--set", "m8=max_flights=8"])
    with pytest.raises(SystemExit) as exc:
        mod.main()
    assert exc.value.code == 2 and "no field 'max_flights'" in capsys.readouterr().err


def test_the_table_counts_falls_per_longest_flight(mod):
    rows = [{"flight": 11, "fell": True, "realized": False}, {"flight": 11, "fell": False, "realized": False},
            {"flight": 8, "fell": False, "realized": True}]
    assert mod.summary("m8", rows, 4, 3.2) == "| m8 | 3 | 1 | 0.25 | 1 | 8: 0/1, 11: 1/2 | 3 |"
    assert mod.summary("off", rows, None, 3.2).startswith("| off | 3 | 1 | - | 1 |")


@pytest.mark.parametrize("argv, says", [
    (["--policy", "v4"], "--policy v4: expected NAME=POLICY_PT"),
    (["--teacher", "--teacher-set", "max_flights=8"], "no field 'max_flights'"),
    (["--teacher-set", "max_flight=0"], "give --teacher too"),
])
def test_a_bad_policy_or_teacher_option_exits_2_before_any_walk(bench_refuses, tmp_path, argv, says):
    assert says in bench_refuses("mpc_flights", "walk", [str(tmp_path), *argv])


def test_the_rows_are_the_references_settings_then_the_teacher_then_the_policies(mod):
    from saytap_eval.sim.controllers.mpc.params import MPCParams
    from saytap_eval.sim.train.teacher import TeacherSettings

    built = [("off", MPCParams(max_flight=0), {"max_flight": 0}), ("m8", MPCParams(), {})]
    rows = mod.controllers(built, TeacherSettings(fields=(("max_flight", 8),)), {"v4": "policy/v4/policy.pt"})
    assert [name for name, _ in rows] == ["off", "m8", "teacher", "v4"]
    assert rows[0][1]().params.max_flight == 0 and rows[1][1]().params.max_flight == 8
    assert rows[2][1]().params.max_flight == 8
    assert [name for name, _ in mod.controllers(built, None, {})] == ["off", "m8"]
