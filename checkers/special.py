"""Checkers for the composition commands 21, 22 and 25 (paper Sec. 4.1).

- 21 trot_suspension: a trot (checkers/gaits.py rules) at the given velocity with a suspension
  phase: all four feet in the air for at least ``MIN_PHASE`` = 2 consecutive steps (40 ms), the
  minimum length of every other phase (judge v3, issue 21; v2 accepted a single 20 ms all-zero
  column, shorter than any swing or stance it would count). GPT-4 failed this mostly by producing
  no all-zero column (reference sheet, section 6). The command asks for a suspension phase, not
  for a share of the cycle (that is the bound's rule).
- 22 trot_fast_leg: forward velocity; every foot steps; the other three legs keep a trot's
  relations (the command is a trot with one leg changed): FL and RR move together (events within
  tau = 40 ms), at a gait's step frequency (1.5-5 Hz), and RL alternates with that diagonal as in
  a trot (touchdowns and lift-offs 20-80% of a cycle, and more than tau, after it, checkers/gaits.py); the named foot
  lifts off more often per cycle than each other foot. Steps are counted with flickers removed (a
  swing or stance of one 20 ms column is not a step, checkers/_rows.py ``MIN_PHASE``), so a
  one-column blip does not make a leg faster. The fast leg's own frequency is not bounded by the
  gait range (it is faster by design); its phases still last at least 40 ms.
- 25 bound_then_pace: the template splits at some step k into a bound (steps 1..k) followed by
  a pace (steps k+1..T), each segment at least 4 steps long and, read as its own cycle, obeying
  every rule of its gait (the bound's suspension phase included).
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.checkers._rows import (
    MIN_PHASE,
    all_step,
    alternate,
    first,
    flight_runs,
    frequency_in,
    liftoffs,
    ms,
    row,
    together,
    velocity_is,
    velocity_sign,
)
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.checkers.gaits import STEP_HZ, gait_reason, offset_range
from saytap_eval.language.constants import SAYTAP_FOOT_ORDER
from saytap_eval.language.template import Template

MIN_SEGMENT = 4


@checker("trot_suspension")
def trot_suspension(t, velocity: float = 0.0) -> Verdict:
    """A trot at ``velocity`` with all four feet in the air for at least ``MIN_PHASE`` steps in a row."""
    reason = velocity_is(t, velocity) or gait_reason(t, "TROT")
    if reason:
        return bad(reason)
    runs = flight_runs(t)
    if not runs:
        cols = np.flatnonzero(t.pattern.sum(axis=0) == 0) + 1
        seen = (f"; all feet are in the air only at step{'s' if cols.size > 1 else ''} "
                f"{', '.join(map(str, cols[:6]))}, never {MIN_PHASE} steps in a row") if cols.size else ""
        return bad(f"no suspension phase of at least {ms(MIN_PHASE)} ({MIN_PHASE} steps with all four feet in "
                   f"the air){seen}: the command asks for a suspension phase")
    where = ", ".join(f"{s + 1}-{s + n}" if n > 1 else f"{s + 1}" for s, n in runs)
    return ok(f"trot at {t.velocity:g} m/s with all feet in the air at steps {where}")


@checker("trot_fast_leg")
def trot_fast_leg(t, foot: str) -> Verdict:
    """Forward trot in which ``foot`` lifts off more often than every other foot."""
    counts = {f: liftoffs(row(t, f)) for f in SAYTAP_FOOT_ORDER}
    slower = [f for f in SAYTAP_FOOT_ORDER if f != foot and counts[f] >= counts[foot]]
    reason = first(
        velocity_sign(t, +1, "a forward velocity"),
        all_step(t),
        _trot_of_the_others(t, foot),
        f"{foot} lifts off {counts[foot]} times per cycle, not more than {', '.join(slower)} "
        f"({', '.join(str(counts[f]) for f in slower)})" if slower else None,
    )
    if reason:
        return bad(reason)
    return ok(f"forward trot at {t.velocity:g} m/s; {foot} steps {counts[foot]} times per cycle, "
              f"the others at most {max(v for f, v in counts.items() if f != foot)}")


def _trot_of_the_others(t, foot: str) -> str | None:
    """The three legs other than ``foot`` keep a trot's relations (module docstring, command 22)."""
    diagonals = (("FL", "RR"), ("FR", "RL"))
    kept = next(d for d in diagonals if foot not in d)
    changed = next(d for d in diagonals if foot in d)
    partner = changed[1 - changed.index(foot)]
    single = (partner, partner)  # one foot as a "pair": its events are its own
    for reason in (lambda: all_step(t),
                   lambda: together(t, *kept, f"the {'-'.join(kept)} diagonal of the trot should still move together"),
                   lambda: frequency_in(t, kept + (partner,), *STEP_HZ,
                                        f"a trot steps at {STEP_HZ[0]:g}-{STEP_HZ[1]:g} Hz"),
                   lambda: alternate(t, kept, single, *offset_range(t, "TROT", kept[0]),
                                     f"{partner} should alternate with the {'-'.join(kept)} diagonal as in a trot")):
        r = reason()
        if r:
            return r
    return None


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
