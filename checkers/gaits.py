"""Gait checkers: bound, trot and pace at a given velocity (commands 6-20).

Rules (paper Sec. 3.1 gait definitions, the prompt's ``prompts/_gait_definitions.j2``, reference
sheet section 2):
- trot: diagonal legs together (FL = RR, FR = RL), the two diagonal pairs alternate;
- pace: same-side legs together (FL = RL, FR = RR), the left and right pairs alternate;
- bound: front legs together (FL = FR), rear legs together (RL = RR), front and rear alternate,
  and a suspension phase (all four feet in the air) of at least ``BOUND_SUSPENSION`` = 25% of the
  cycle, the share the prompt's definition names ("a long suspension phase in which all feet are
  off the ground, for example at least 25% of the cycle"; the prompt's own bound example has 31%);
- every foot steps: its row, flickers removed, both lifts and lands. A swing or stance shorter
  than 2 control steps (40 ms) is a flicker, not a step (checkers/_rows.py ``MIN_PHASE``);
- both pairs step the same number of times per cycle (every foot the same count), and the pairs
  alternate: their rows differ at >= 20% of the steps (which rejects a pronk) and their
  touchdowns interleave, one pair landing between two landings of the other, never at once;
- velocity: in place 0, slowly +-0.5, fast +-1.0, forward > 0, backward < 0.
"Together" allows a slip at <= 10% of the steps (checkers/_rows.py). Rows are compared over the
whole cycle; a suspension run counts only when it lasts at least 2 steps.
"""

from __future__ import annotations

from saytap_eval.language.checkers._rows import (
    all_step,
    apart,
    first,
    interleaved,
    same_step_count,
    suspension_share,
    together,
    velocity_is,
)
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok

BOUND_SUSPENSION = 0.25
"""Least share of a bound's cycle with all four feet off the ground (the prompt's definition)."""

GAIT_RULES = {
    "TROT": (("FL", "RR"), ("FR", "RL"), ("FL", "FR"), "a trot moves diagonal legs together"),
    "PACE": (("FL", "RL"), ("FR", "RR"), ("FL", "FR"), "a pace moves same-side legs together"),
    "BOUND": (("FL", "FR"), ("RL", "RR"), ("FL", "RL"), "a bound moves the front legs together and the rear legs together"),
}


def gait_reason(t, gait: str) -> str | None:
    """None if the template is the named gait, else why not."""
    p1, p2, cross, why = GAIT_RULES[gait]
    name = gait.lower()
    alternate = f"in a {name} the {'-'.join(p1)} pair and the {'-'.join(p2)} pair alternate"
    return first(
        all_step(t),
        together(t, *p1, why),
        together(t, *p2, why),
        same_step_count(t, p1 + p2, f"in a {name} both pairs step the same number of times per cycle"),
        apart(t, *cross, alternate),
        interleaved(t, p1[0], p2[0], alternate),
        _suspension(t) if gait == "BOUND" else None,
    )


def _suspension(t) -> str | None:
    share = suspension_share(t)
    if share >= BOUND_SUSPENSION - 1e-9:
        return None
    return (f"all four feet are off the ground for {share:.0%} of the cycle: a bound needs a suspension phase "
            f"of at least {BOUND_SUSPENSION:.0%} (runs of 2 steps or more)")


@checker("gait")
def check_gait(t, gait: str, velocity: float) -> Verdict:
    """A bound, trot or pace (rules in the module docstring) at exactly ``velocity``."""
    reason = first(velocity_is(t, velocity), gait_reason(t, gait))
    if reason:
        return bad(reason)
    extra = f", {suspension_share(t):.0%} of the cycle in flight" if gait == "BOUND" else ""
    return ok(f"{gait.lower()} at {t.velocity:g} m/s: pairs move together and alternate as they should{extra}")
