"""The MPC's contact schedule: flight phases cut to ``MPCParams.max_flight`` (``schedule.limit_flights``),
on hand-made patterns, and the long-flight bound it keeps standing in closed loop."""

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.controllers.mpc.schedule import Schedule, limit_flights

# A bound in place written by a model in the replayed answers (SayTap rows FL, FR, RL, RR): front pair
# down 9 of 24 columns, rear pair 4 later, then an 11-column (0.22 s) flight landing on the front pair.
LONG_BOUND = ["111111111000000000000000"] * 2 + ["000011111111100000000000"] * 2


def _rows(*rows):
    return np.array([[int(c) for c in r] for r in rows], dtype=np.uint8)


def test_a_long_flight_ends_on_four_feet_after_max_flight_columns():
    pat = _rows(*LONG_BOUND)
    out = limit_flights(pat, 3)
    assert (out[:, :13] == pat[:, :13]).all()  # every stance as scheduled
    assert not out[:, 13:16].any()  # the flight's first 3 columns stay flight
    assert out[:, 16:].all()  # then all four feet are down until the front pair's stance
    assert pat.sum() < out.sum()


def test_a_flight_across_the_cycle_edge_is_cut_from_its_own_start():
    pat = np.roll(_rows(*LONG_BOUND), 6, axis=1)  # the flight runs from column 19 through column 5
    out = limit_flights(pat, 4)
    assert not out[:, [19, 20, 21, 22]].any()
    assert out[:, [23, 0, 1, 2, 3, 4, 5]].all()
    assert (out[:, 6:19] == pat[:, 6:19]).all()


@pytest.mark.parametrize("pattern, max_flight", [
    (_rows(*LONG_BOUND), 0),  # off
    (_rows(*LONG_BOUND), 11),  # no flight longer than the limit
    (_rows(*["11110000000000"] * 4), 3),  # a pronk lands on four feet: kept
    (np.zeros((4, 10), dtype=np.uint8), 3),  # all flight: nothing to land on
    (_rows("1100", "0110", "0011", "1001"), 1),  # no flight at all
])
def test_patterns_it_leaves_alone(pattern, max_flight):
    assert (limit_flights(pattern, max_flight) == pattern).all()


def test_pronks_true_cuts_a_pronks_flight_too():
    pronk = _rows(*["11110000000000"] * 4)
    out = limit_flights(pronk, 3, pronks=True)
    assert not out[:, 4:7].any() and out[:, 7:].all() and (out[:, :4] == 1).all()


def test_schedule_previews_the_cut_pattern():
    t = Template.from_rows(LONG_BOUND, 0.0)
    assert Schedule(t).max_flight == 11
    cut = Schedule(t, max_flight=8)
    assert cut.max_flight == 8
    assert not cut.horizon(12, 8).any()  # steps 12..19 realize columns 13..20: the flight's first 8
    assert cut.horizon(20, 3).all()  # columns 21..23, the flight's last 3: four feet down


def test_the_long_bound_falls_without_the_cut_and_stands_with_it():
    pytest.importorskip("mujoco")
    pytest.importorskip("proxsuite")
    from saytap_eval.sim.controllers.mpc import MPCReference
    from saytap_eval.sim.controllers.mpc.params import MPCParams
    from saytap_eval.sim.rollout import simulate

    t = Template.from_rows(LONG_BOUND, 0.0)
    plain, cut = (simulate([t], MPCReference(MPCParams(max_flight=m), processes=1), seconds=3.0, seed=0)[0]
                  for m in (0, 8))
    assert plain.fell
    assert not cut.fell


def test_no_benchmark_template_but_the_paper_bounds_is_cut_at_8():
    """The wide suite's flights are short or land on four feet: ``max_flight = 8`` changes none of its
    templates (their rollouts stay what the card measured); of the paper suite, its bounds."""
    from saytap_eval.sim.benchmark.suites import cases

    def cut(case):
        return not (Schedule(case.template, 8).pattern == Schedule(case.template).pattern).all()

    assert not any(cut(c) for c in cases("wide", 2))
    assert {c.family for c in cases("paper", 2) if cut(c)} == {"BOUND"}  # 0.20-0.26 s flights
