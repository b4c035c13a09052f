"""Template geometry of the MPC (``controllers.mpc.plan``) on hand-made patterns: which swings are
flights, and the speed cap of their templates' long stances (``MPCParams.max_stroke``)."""

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.a1 import CONTROL_DT
from saytap_eval.sim.controllers.mpc import plan
from saytap_eval.sim.controllers.mpc.controller import FLIGHT_SWING
from saytap_eval.sim.controllers.mpc.schedule import Schedule

# SayTap rows (FL, FR, RL, RR). A pronk at 1 m/s: 16 columns on all four feet (0.32 s), a 0.08 s flight.
LONG_PRONK = ["11111111111111110000"] * 4
# A bound: front pair then rear pair, a brief flight after each; its swings are mostly not flight.
BOUND = ["11111000000000000000"] * 2 + ["00000000001111100000"] * 2
# A trot at duty 0.4: diagonal pairs (FL with RR, FR with RL), a brief flight between them.
TROT = ["1111000000", "0000011110", "0000011110", "1111000000"]


def _schedule(rows, v=1.0):
    return Schedule(Template.from_rows(rows, v), max_flight=8)


def _cap(sched, max_stroke):
    """The controller's cap: the stroke speed over the schedule's own flight swings."""
    return plan.stroke_speed(sched, max_stroke, plan.flight_swings(sched, FLIGHT_SWING))


def test_a_pronks_swings_are_flights_and_a_bounds_are_not():
    assert plan.flight_swings(_schedule(LONG_PRONK), FLIGHT_SWING).any()
    bound = _schedule(BOUND)
    assert (~bound.pattern.any(axis=0)).any()  # it has flight columns
    assert not plan.flight_swings(bound, FLIGHT_SWING).any()


def test_the_stroke_cap_is_the_longest_stance_over_its_time():
    cap = _cap(_schedule(LONG_PRONK), 0.22)
    assert cap == pytest.approx(0.22 / (16 * CONTROL_DT))  # 0.69 m/s: 0.22 m in 0.32 s


@pytest.mark.parametrize("rows", [BOUND, TROT], ids=["bound", "trot"])
def test_brief_flights_inside_longer_swings_are_not_capped(rows):
    assert (~_schedule(rows).pattern.any(axis=0)).any()  # flights, but inside longer swings
    assert _cap(_schedule(rows), 0.22) == np.inf


def test_a_cap_of_zero_caps_nothing():
    assert _cap(_schedule(LONG_PRONK), 0.0) == np.inf


def test_a_bound_whose_long_flight_is_cut_is_capped_too():
    """The cut (``max_flight`` 8) ends the flight on four feet, so the rear pair's swing is all flight."""
    rows = ["111111111000000000000000"] * 2 + ["000011111111100000000000"] * 2  # an 11-column flight
    sched = _schedule(rows)
    assert plan.flight_swings(sched, FLIGHT_SWING)[2:].any() and not plan.flight_swings(sched, FLIGHT_SWING)[:2].any()
    assert _cap(sched, 0.22) == pytest.approx(0.22 / (12 * CONTROL_DT))  # the front pair's 12
