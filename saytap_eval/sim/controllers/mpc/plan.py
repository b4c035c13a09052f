"""Template-derived geometry, computed once per template: where the com and the feet should stand.

Pure functions of the schedule (schedule.py) and the nominal hip positions (body frame, xy of the
thigh origins, Menagerie order). See ``params.MPCParams`` for why each rule exists.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.sim.a1 import CONTROL_DT
from saytap_eval.sim.controllers.mpc.schedule import Schedule


def support_offset(sched: Schedule, hips: np.ndarray) -> np.ndarray:
    """(2,) body-frame xy of the cycle-mean centroid of the stance feet's nominal positions."""
    cents = [hips[c.astype(bool)].mean(axis=0) for c in sched.pattern.T if c.any()]
    return np.mean(cents, axis=0) if cents else np.zeros(2)


def stance_offsets(sched: Schedule, hips: np.ndarray, narrow: float, narrow_long: float,
                   narrow_ramp: tuple[float, float]) -> np.ndarray:
    """(4, 2) body-frame xy shift of each leg's footholds toward the body centre.

    Each leg moves by -beta times the mean centroid of the legs it shares stance with; beta grows
    from ``narrow`` to ``narrow_long`` as the cycle's duration goes over ``narrow_ramp`` (s).
    """
    lo, hi = narrow_ramp
    share = np.clip((sched.T * CONTROL_DT - lo) / (hi - lo), 0.0, 1.0)
    beta = narrow + share * (narrow_long - narrow)
    out = np.zeros((4, 2))
    for i in range(4):
        cols = [c.astype(bool) for c in sched.pattern.T if c[i]]
        if cols and not sched.always_down[i]:
            out[i] = -beta * np.mean([hips[c].mean(axis=0) for c in cols], axis=0)
    return out


def support_gap(points: np.ndarray) -> float:
    """Distance (m) from the body centre to the support of 1-2 feet (0 for 3+, inf for none)."""
    if len(points) == 0:
        return np.inf
    if len(points) >= 3:
        return 0.0
    if len(points) == 1:
        return float(np.linalg.norm(points[0]))
    a, b = points
    u = np.clip(-a @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
    return float(np.linalg.norm(a + u * (b - a)))


def catch_plan(sched: Schedule, hips: np.ndarray, catch_offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Per leg, the control steps [start, until) of a first swing that is cut short; -1 where none.

    The legs that lift at the first step any leg lifts are cut short when the feet left down stand
    (nominally) further than ``catch_offset`` from the com: a bound's front pair, a pace's lateral pair.
    """
    start, until = np.full(4, -1), np.full(4, -1)
    k0 = 0
    while sched.contact(k0).all() and k0 < sched.T:
        k0 += 1
    stance = sched.contact(k0)
    if not stance.any() or support_gap(hips[stance]) <= catch_offset:
        return start, until
    for i in np.flatnonzero(~stance & ~sched.always_up):
        start[i], until[i] = k0, k0 + sched.steps_to_touchdown(i, k0)
    return start, until


def flight_swings(sched: Schedule, share: float) -> np.ndarray:
    """(4, T) bool: the columns where a leg swings in a flight that is at least ``share`` of its swing.

    A pronk's swings are (nearly) all flight, and so is the rear pair's swing of a bound whose long
    flight ``limit_flights`` ends on four feet; the brief flight inside a trot's or bound's longer
    swing is not one (``MPCParams.flight_legs`` acts only on these: on every flight it took those
    swings' lift away, 6 -> 24 falls of 60 training bounds, 0 -> 6 trots and 0 -> 10 paces).
    """
    flight = sched.flight_len[None, :]
    return (flight > 0) & (flight >= share * sched.run_len) & (sched.pattern == 0)


def stroke_speed(sched: Schedule, max_stroke: float, swings: np.ndarray) -> float:
    """The fastest speed (m/s) at which the longest stance covers ``max_stroke`` m (inf: no cap).

    Only templates with a swing that is mostly flight (``swings``, the schedule's ``flight_swings``:
    a pronk's, and the rear pair's of a bound whose long flight ``limit_flights`` cuts to four feet
    down) are capped; 0 caps none.

    While all four feet stand the com travels speed x stance time over them; on a pronk at 1 m/s a
    stance of 0.3 m or more left every leg at its full reach (0.36 m hip to foot) at the standing
    height the fall rule allows (App. C.3), with no push left for the takeoff.
    """
    if max_stroke <= 0 or not np.asarray(swings).any():
        return np.inf
    longest = int(sched.run_len[sched.pattern == 1].max())  # any leg's longest stance, in columns
    return max_stroke / (longest * CONTROL_DT)
