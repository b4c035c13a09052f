"""bench/mpc_params.py: its settings parse into MPCParams, bad ones are refused, and a short run counts."""

import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("mpc_params")


def test_settings_parse_into_the_params_and_leave_the_defaults_alone(mod):
    name, fields = mod.parse_setting("h24=srb.horizon=24,narrow_long=0.6,hold_heading=False")
    assert name == "h24" and fields == {"srb.horizon": 24, "narrow_long": 0.6, "hold_heading": False}
    p = mod.params_from(fields)
    assert (p.srb.horizon, p.narrow_long, p.hold_heading) == (24, 0.6, False)
    from saytap_eval.sim.controllers.mpc import MPCParams

    assert MPCParams().srb.horizon == 16 and mod.parse_setting("base=") == ("base", {})
    t = mod.params_from({"flight_tuck": 0.03}, "teacher")  # over the teacher's: its position and heading rules kept
    assert (t.hold_position, t.hold_heading, t.flight_tuck) == ("standing", False, 0.03)
    assert mod.params_from({}).hold_position == "always"


@pytest.mark.parametrize("text, says", [
    ("h24", "expected NAME=FIELD=VALUE"),
    ("=srb.horizon=24", "expected NAME=FIELD=VALUE"),
    ("h=srb.horizon", "is not FIELD=VALUE"),
    ("h=srb.horizon=tall", "is not a number"),
])
def test_malformed_settings_are_refused(mod, text, says):
    with pytest.raises(ValueError, match=says):
        mod.parse_setting(text)


def test_an_unknown_field_is_refused(mod):
    for key in ("horizon", "srb.horizons", "qp.horizon"):
        with pytest.raises(ValueError, match=f"no field '{key}'"):
            mod.params_from({key: 1})


def test_a_short_run_counts_every_case_of_the_family(mod):
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    rows = mod.measure("PRONK", [20], 1, 0.2, "nominal", mod.params_from({}))
    assert [r["T"] for r in rows] == [20, 20, 20]  # the wide suite's pronks: three velocities
    assert all(isinstance(r["fell"], bool) and isinstance(r["goals_met"], bool) for r in rows)
    assert mod.summary("base", rows, None, 1.0).startswith("| base | 3 |")
    assert all(0 <= r["contact_agreement"] <= 1 and 0 <= r["swing_recall"] <= 1 for r in rows)
    cells = mod.summary("base", rows, None, 1.0).split(" | ")
    assert float(cells[5]) == pytest.approx(sum(r["contact_agreement"] for r in rows) / 3, abs=5e-4)


def test_a_mean_leaves_out_the_runs_without_a_value(mod):
    rows = [{"swing_recall": 0.8}, {"swing_recall": None}, {"swing_recall": 0.9}]
    assert mod.mean_of(rows, "swing_recall") == "0.850" and mod.mean_of(rows[1:2], "swing_recall") == "-"


def test_the_paper_suite_gives_its_own_cases(mod):
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    from saytap_eval.sim.benchmark.suites import cases

    rows = mod.measure("BOUND", [], 1, 0.1, "nominal", mod.params_from({"max_flight": 8}), "paper")
    want = [c for c in cases("paper", 1) if c.family == "BOUND"]
    assert [(r["T"], r["velocity"]) for r in rows] == [(c.T, c.velocity) for c in want] and rows


def test_training_draws_replace_the_suite_and_are_seeded(mod):
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    a, b = mod.drawn("BOUND", 3, 5), mod.drawn("BOUND", 3, 5)
    assert [c.template.pattern.tolist() for c in a] == [c.template.pattern.tolist() for c in b]
    assert [c.template.pattern.tolist() for c in a] != [c.template.pattern.tolist() for c in mod.drawn("BOUND", 3, 6)]
    rows = mod.measure("BOUND", [], 2, 0.1, "nominal", mod.params_from({}), draws=3, draw_seed=5)
    assert [(r["T"], r["velocity"]) for r in rows] == [(c.T, c.velocity) for c in a]  # one seed, the draws' order
