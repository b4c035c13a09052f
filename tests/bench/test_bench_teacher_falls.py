"""bench/teacher_falls.py: distill's teacher options are read as distill reads them (bench/_args.py,
also for bench/teacher_suite.py), and the tables count."""


import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("teacher_falls")


@pytest.mark.parametrize("name, simulate", [("teacher_falls", "episodes"), ("teacher_suite", "teacher_rows")])
@pytest.mark.parametrize("argv, says", [
    (["--teacher-latency", "own"], "--teacher-latency: 'robot' or a number"),
    (["--teacher-set", "narrow_long"], "--teacher-set: 'narrow_long' is not FIELD=VALUE"),
    (["--teacher-set", "narow_long=0.9"], "no field 'narow_long'"),
])
def test_bad_teacher_options_exit_2_before_any_simulation(bench_refuses, name, simulate, argv, says):
    assert says in bench_refuses(name, simulate, argv)


def test_the_tables_count_falls_per_group(mod):
    rows = [{"family": "BOUND", "fell": True, "nominal": False, "latency": 3, "damping": 2.0, "friction": 0.4},
            {"family": "BOUND", "fell": False, "nominal": True, "latency": 0, "damping": 0.0, "friction": 0.6},
            {"family": "TROT", "fell": False, "nominal": False, "latency": 1, "damping": 0.2, "friction": 1.0}]
    assert "| BOUND | 1 / 2 | 0.50 |" in mod.table(rows, "family")
    assert "| randomized | 1 / 2 | 0.50 |" in mod.table(rows, "dynamics")
    damping = mod.table(rows, "thigh/calf damping")
    assert "| > 1.5 | 1 / 1 | 1.00 |" in damping and "| <= 0.5 | 0 / 1 | 0.00 |" in damping
