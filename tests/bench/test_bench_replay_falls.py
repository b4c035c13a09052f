"""bench/replay_falls.py: which trials it takes from a run folder, the flight cut, and a short trace."""

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.runs.folder import TrialRecord, write_config, write_trials


@pytest.fixture
def mod(bench_script):
    return bench_script("replay_falls")


def _trial(k, verdict, status, rows=("1100", "1100", "0011", "0011"), reference=None):
    extra = {} if reference is None else {"reference": {"fell": reference == "fell"}}
    return TrialRecord.build(interface="ours", command=12, trial=k, status="ok", verdict=verdict,
                             sim={"status": status, "fell": status == "fell"}, template=list(rows), velocity=1.0,
                             extra=extra)


def test_takes_the_accepted_trials_that_fell_only(mod, tmp_path):
    write_trials(tmp_path, [_trial(0, "correct", "fell"), _trial(1, "correct", "ok"), _trial(2, "incorrect", "fell"),
                            _trial(3, "correct", "fell", rows=("1111",) * 4)])
    got = mod.fallen_accepted(mod.executed([tmp_path]))
    assert [label for label, _ in got] == ["ours 12/0", "ours 12/3"]
    assert got[0][1].velocity == 1.0 and got[1][1].pattern.all()


def test_reference_falls_adds_the_accepted_trials_the_reference_fell_on_and_says_who_fell(mod, tmp_path):
    write_trials(tmp_path, [_trial(0, "correct", "fell", reference="fell"), _trial(1, "correct", "ok", reference="fell"),
                            _trial(2, "correct", "fell", reference="ok"), _trial(3, "correct", "ok", reference="ok"),
                            _trial(4, "incorrect", "ok", reference="fell"), _trial(5, "correct", "ok")])
    got = [label for label, _ in mod.fallen_accepted(mod.executed([tmp_path]), reference=True)]
    assert got == ["ours 12/0 (both fell)", "ours 12/1 (the reference fell)", "ours 12/2 (the controller fell)"]
    assert [label for label, _ in mod.fallen_accepted(mod.executed([tmp_path]))] == ["ours 12/0", "ours 12/2"]
    t = {"fell": np.array([-1, 30, 5])}
    cases = [(label, None) for label in got]
    assert mod.count_line("x", cases, t) == "- x: 2 of 3 fall (ours 12/1 (the reference fell); ours 12/2 (the controller fell))"
    assert mod.count_line("x", cases, {"fell": np.array([-1, -1, -1])}) == "- x: 0 of 3 fall"


def test_cut_flights_cuts_a_bound_and_a_pronk(mod):
    bound = Template.from_rows(["1100000000"] * 2 + ["0011000000"] * 2, 1.0)  # flight columns 4-9
    out = mod.cut_flights(bound, 2)
    assert not out.pattern[:, 4:6].any() and out.pattern[:, 6:].all() and out.velocity == 1.0
    pronk = Template.from_rows(["1110000000"] * 4)
    assert mod.cut_flights(pronk, 3).pattern[:, 6:].all()


def test_a_trace_records_height_and_tilt_until_the_fall(mod):
    pytest.importorskip("mujoco")
    from saytap_eval.sim.controllers.base import ZeroPolicy

    stand = Template.from_rows(["1111"] * 4)
    t = mod.trace(ZeroPolicy(), [stand], seconds=0.4)  # the default pose without a policy sinks
    k = int(t["fell"][0])
    assert 0 < k < 20 and np.isfinite(t["z"][0, :k + 1]).all() and np.isnan(t["z"][0, k + 1:]).all()
    assert t["z"][0, 0] > 0.3 and t["z"][0, k] < 0.27 and np.nanmax(t["tilt"]) < 10  # it sinks, upright
    assert "\n".join(mod.rows([("stand", stand)], "zero", t, 5)).startswith(f"| stand | zero | {k} |")


def test_bad_arguments_exit_2(mod, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        mod.main([str(tmp_path), "--policy", "x=/no/such.pt"])
    assert exc.value.code == 2 and "NAME=POLICY_PT" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        mod.main([str(tmp_path)])
    assert exc.value.code == 2 and "nothing to walk" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        mod.main([str(tmp_path), "--set", "x=no_such_field=1"])
    assert exc.value.code == 2 and "--set" in capsys.readouterr().err
    write_config(tmp_path, {"identity": {}})
    write_trials(tmp_path, [_trial(0, "correct", "fell")])  # a run folder without the reference's walk
    with pytest.raises(SystemExit) as exc:
        mod.main([str(tmp_path), "--reference", "--reference-falls"])
    assert exc.value.code == 2 and "no walk of the reference" in capsys.readouterr().err


def test_the_reference_stands_where_no_policy_sinks(mod):
    """``trace(None, ...)`` walks the templates with the reference MPC: a stand it holds upright."""
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    stand = Template.from_rows(["1111"] * 4)
    t = mod.trace(None, [stand], seconds=0.4)
    assert int(t["fell"][0]) == -1 and np.nanmin(t["z"][0]) > 0.27 and np.nanmax(t["tilt"]) < 10


def test_seeds_count_each_distinct_template_once_under_every_initial_state(mod):
    """``--seeds``: a template written in two trials is walked once per seed; the count is per template."""
    a, b = Template.from_rows(["1100", "1100", "0011", "0011"], 1.0), Template.from_rows(["1111"] * 4)
    once = mod.distinct([("ours 1/0", a), ("ours 1/1", a), ("gait 2/0", b)])
    assert [label for label, _ in once] == ["ours 1/0; ours 1/1", "gait 2/0"]
    walked = []

    def fake_trace(policy, templates, seed, params):  # the first falls under the odd seeds, the second never
        walked.append((len(templates), seed))
        return {"fell": np.array([5 if seed % 2 else -1, -1])}

    assert mod.seed_falls("p", [t for _, t in once], 4, walk=fake_trace).tolist() == [2, 0]
    assert walked == [(2, 0), (2, 1), (2, 2), (2, 3)]
    walked.clear()  # seed 0's falls from the list's own trace: seed 0 is not walked again
    assert mod.seed_falls("p", [t for _, t in once], 4, walk=fake_trace, seed0=[-1, 7]).tolist() == [2, 1]
    assert walked == [(2, 1), (2, 2), (2, 3)]


def test_a_templates_walk_does_not_depend_on_its_batch(mod):
    """What lets ``--seeds`` reuse the list's seed-0 trace for the distinct templates."""
    pytest.importorskip("mujoco")
    from saytap_eval.sim.controllers.base import ZeroPolicy

    a, b = Template.from_rows(["1111"] * 4), Template.from_rows(["1100", "1100", "0011", "0011"], 1.0)
    alone, batch = mod.trace(ZeroPolicy(), [a], seconds=0.3), mod.trace(ZeroPolicy(), [b, a, b], seconds=0.3)
    assert alone["fell"][0] == batch["fell"][1] and np.array_equal(alone["z"][0], batch["z"][1], equal_nan=True)


def test_a_bad_seed_count_exits_2(mod, tmp_path, capsys):
    write_config(tmp_path, {"identity": {}})
    write_trials(tmp_path, [_trial(0, "correct", "fell")])
    with pytest.raises(SystemExit) as exc:
        mod.main([str(tmp_path), "--reference", "--seeds", "-1"])
    assert exc.value.code == 2 and "--seeds -1" in capsys.readouterr().err
