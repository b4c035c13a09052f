"""Gait checkers: bound, trot and pace at a given velocity (commands 6-20).

Rules (paper Sec. 3.1 gait definitions, reference sheet section 2):
- trot: diagonal legs together (FL = RR, FR = RL), the two diagonal pairs out of phase;
- pace: same-side legs together (FL = RL, FR = RR), the left and right pairs out of phase;
- bound: front legs together (FL = FR), rear legs together (RL = RR), front and rear out of phase;
- every foot steps (its row both lifts and lands);
- velocity: in place 0, slowly +-0.5, fast +-1.0, forward > 0, backward < 0.
"Together" allows a slip at <= 10% of the steps; "out of phase" needs the rows to differ at
>= 20% of the steps (see checkers/_rows.py), which rejects a pronk (all four feet together). Rows are compared over the whole cycle.
"""

from __future__ import annotations

from . import Verdict, bad, checker, ok
from ._rows import all_step, apart, first, together, velocity_is

GAIT_RULES = {
    "TROT": (("FL", "RR"), ("FR", "RL"), ("FL", "FR"), "a trot moves diagonal legs together"),
    "PACE": (("FL", "RL"), ("FR", "RR"), ("FL", "FR"), "a pace moves same-side legs together"),
    "BOUND": (("FL", "FR"), ("RL", "RR"), ("FL", "RL"), "a bound moves the front legs together and the rear legs together"),
}


def gait_reason(t, gait: str) -> str | None:
    """None if the template is the named gait, else why not."""
    p1, p2, cross, why = GAIT_RULES[gait]
    name = gait.lower()
    return first(
        all_step(t),
        together(t, *p1, why),
        together(t, *p2, why),
        apart(t, *cross, f"in a {name} the {'-'.join(p1)} pair and the {'-'.join(p2)} pair alternate"),
    )


@checker("gait")
def check_gait(t, gait: str, velocity: float) -> Verdict:
    """A bound, trot or pace (rules in the module docstring) at exactly ``velocity``."""
    reason = first(velocity_is(t, velocity), gait_reason(t, gait))
    if reason:
        return bad(reason)
    return ok(f"{gait.lower()} at {t.velocity:g} m/s: pairs move together and alternate as they should")
