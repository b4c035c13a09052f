"""bench/teacher_declines.py: the teacher's falls on training draws per family, and the CLI's checks."""

import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("teacher_declines")


def test_cli_refuses_bad_counts_and_families(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main(["--draws", "0"])
    assert "--draws" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--family", "GALLOP"])
    assert "unknown family GALLOP" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--teacher-set", "no_such_field=1"])
    assert "no_such_field" in capsys.readouterr().err


def test_falls_are_counted_per_family_and_speed(mod):
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    from saytap_eval.sim.train.distill import default_config

    params = default_config().teacher.params()
    rows = mod.falls_by_family(["TROT", "PRONK"], 3, 11, 0.5, params, 1)
    assert [r["family"] for r in rows] == ["TROT", "PRONK"]
    for r in rows:
        assert r["draws"] == 3 and 0 <= r["falls"] <= 3
        assert sum(n for _, n in r["by_speed"].values()) == 3
        assert sum(f for f, _ in r["by_speed"].values()) == r["falls"]
    again = mod.falls_by_family(["TROT", "PRONK"], 3, 11, 0.5, params, 1)
    assert again == rows  # seeded draws, deterministic rollouts


def test_fallen_lines_name_the_cycle_flight_and_step(mod):
    import numpy as np

    from saytap_eval.language.template import Template

    t = Template(np.array([[1, 1, 0, 0, 0]] * 4, dtype=np.uint8), 1.0)
    row = {"family": "PRONK", "fallen": [(t, 12)]}
    assert mod.fallen_lines(row) == ["- PRONK T 5, v +1 m/s, longest flight 3 columns (0.06 s): fell at step 12"]
