"""Standing checkers: rows that never change (commands 1-5, 23, 24).

Rules: velocity 0 for every stand; "on the ground" rows are all 1, "in the air" rows all 0.
Command 24 ("walk with 3 legs, rear right always in the air") needs the RR row all 0, the
other three feet stepping (flickers shorter than 2 control steps are not steps, checkers/_rows.py),
a non-zero velocity (walking goes somewhere) and, since a walk moves its legs one at a time, the
three legs swinging at different times: no two of them lift off within tau = 40 ms of each other
(judge v3, checkers/_rows.py; v2 let three legs lifting in unison pass as a walk). Walking
frequency is not bounded: a slow walk is still a walk.
"""

from __future__ import annotations

from saytap_eval.language.checkers._rows import (
    TAU_TEXT,
    all_step,
    const,
    cyc,
    first,
    liftoff_steps,
    ms,
    row,
    velocity_is,
)
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.constants import SAYTAP_FOOT_ORDER, TAU_STEPS


def _stand(t, air: tuple[str, ...]) -> Verdict:
    reasons = [velocity_is(t, 0.0)]
    reasons += [const(t, f, 0 if f in air else 1) for f in SAYTAP_FOOT_ORDER]
    reason = first(*reasons)
    if reason:
        return bad(reason)
    if not air:
        return ok("velocity 0 and all four feet stay on the ground")
    return ok(f"velocity 0; {', '.join(air)} in the air, the others on the ground throughout")


@checker("stand_still")
def stand_still(t) -> Verdict:
    """Velocity 0 and all four rows all 1."""
    return _stand(t, ())


@checker("lift_leg")
def lift_leg(t, foot: str) -> Verdict:
    """Velocity 0; ``foot``'s row all 0, the other three rows all 1."""
    return _stand(t, (foot,))


@checker("stand_on")
def stand_on(t, feet: list[str]) -> Verdict:
    """Velocity 0; the rows of ``feet`` all 1 and the other rows all 0."""
    return _stand(t, tuple(f for f in SAYTAP_FOOT_ORDER if f not in feet))


def swing_apart(t, feet) -> str | None:
    """None if no two of ``feet`` lift off within tau of each other (legs swinging at different times)."""
    lifts = {f: liftoff_steps(row(t, f)) for f in feet}
    for i, a in enumerate(feet):
        for b in feet[i + 1:]:
            for x in lifts[a]:
                for y in lifts[b]:
                    gap = abs(cyc(y - x, t.T))
                    if gap <= TAU_STEPS:
                        return (f"{a} and {b} lift off together (steps {x + 1} and {y + 1}, {ms(gap)} apart, "
                                f"within {TAU_TEXT}): in a walk the legs swing at different times")
    return None


@checker("three_legs")
def three_legs(t, foot: str) -> Verdict:
    """``foot``'s row all 0, the other three feet step and lift off at different times, velocity non-zero."""
    others = tuple(f for f in SAYTAP_FOOT_ORDER if f != foot)
    reason = first(
        const(t, foot, 0),
        all_step(t, others),
        None if abs(t.velocity) > 1e-6 else "velocity is 0 m/s but walking needs a non-zero velocity",
    ) or swing_apart(t, others)
    if reason:
        return bad(reason)
    return ok(f"{foot} stays in the air while {', '.join(others)} step at {t.velocity:g} m/s")

