"""Checkers for the composition commands 21, 22 and 25 (paper Sec. 4.1).

- 21 trot_suspension: a trot (checkers/gaits.py rules) at the given velocity with at least one
  step where every foot is in the air (an all-zero column). GPT-4 failed this mostly by
  producing no all-zero column (reference sheet, section 6). One column is enough here: the
  command asks for a suspension phase, not for a share of the cycle (that is the bound's rule).
- 22 trot_fast_leg: forward velocity; FL and RR still move together (the untouched diagonal);
  every foot steps; the named foot lifts off more often per cycle than each other foot. Steps are
  counted with flickers removed (a swing or stance of one 20 ms column is not a step,
  checkers/_rows.py ``MIN_PHASE``), so a one-column blip does not make a leg faster.
- 25 bound_then_pace: the template splits at some step k into a bound (steps 1..k) followed by
  a pace (steps k+1..T), each segment at least 4 steps long and, read as its own cycle, obeying
  every rule of its gait (the bound's suspension phase included).
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.checkers._rows import all_step, first, liftoffs, row, together, velocity_is, velocity_sign
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.checkers.gaits import gait_reason
from saytap_eval.language.constants import SAYTAP_FOOT_ORDER
from saytap_eval.language.template import Template

MIN_SEGMENT = 4


@checker("trot_suspension")
def trot_suspension(t, velocity: float = 0.0) -> Verdict:
    """A trot at ``velocity`` with at least one all-zero column (a suspension phase)."""
    reason = first(velocity_is(t, velocity), gait_reason(t, "TROT"))
    if reason:
        return bad(reason)
    flight = np.flatnonzero(t.pattern.sum(axis=0) == 0) + 1
    if flight.size == 0:
        return bad("no step has all four feet in the air: the command asks for a suspension phase")
    return ok(f"trot at {t.velocity:g} m/s with all feet in the air at steps {', '.join(map(str, flight[:6]))}")


@checker("trot_fast_leg")
def trot_fast_leg(t, foot: str) -> Verdict:
    """Forward trot in which ``foot`` lifts off more often than every other foot."""
    counts = {f: liftoffs(row(t, f)) for f in SAYTAP_FOOT_ORDER}
    slower = [f for f in SAYTAP_FOOT_ORDER if f != foot and counts[f] >= counts[foot]]
    reason = first(
        velocity_sign(t, +1, "a forward velocity"),
        all_step(t),
        together(t, "FL", "RR", "the FL-RR diagonal of the trot should still move together"),
        f"{foot} lifts off {counts[foot]} times per cycle, not more than {', '.join(slower)} "
        f"({', '.join(str(counts[f]) for f in slower)})" if slower else None,
    )
    if reason:
        return bad(reason)
    return ok(f"forward trot at {t.velocity:g} m/s; {foot} steps {counts[foot]} times per cycle, "
              f"the others at most {max(v for f, v in counts.items() if f != foot)}")


@checker("bound_then_pace")
def bound_then_pace(t) -> Verdict:
    """A bound segment (steps 1..k) followed by a pace segment (steps k+1..T)."""
    if t.T < 2 * MIN_SEGMENT:
        return bad(f"a template of {t.T} steps is too short to hold a bound and then a pace")
    for k in range(MIN_SEGMENT, t.T - MIN_SEGMENT + 1):
        head = Template(t.pattern[:, :k], t.velocity)
        tail = Template(t.pattern[:, k:], t.velocity)
        if gait_reason(head, "BOUND") is None and gait_reason(tail, "PACE") is None:
            return ok(f"steps 1-{k} bound and steps {k + 1}-{t.T} pace")
    whole_bound = gait_reason(t, "BOUND") is None
    whole_pace = gait_reason(t, "PACE") is None
    if whole_bound or whole_pace:
        return bad(f"the whole template is a {'bound' if whole_bound else 'pace'}: the command asks for a bound and then a pace")
    return bad("no split point makes the first part a bound and the rest a pace")
