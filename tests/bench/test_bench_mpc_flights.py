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
