"""Gait checkers: bound, trot and pace at a given velocity (commands 6-20).

Judge v3 (issue 21): every rule is stated on touchdown and lift-off events and their times
(checkers/_rows.py), so a gait gets the same verdict at every cycle length T.

Rules, in the order they are checked (the first that fails is the reason):

1. **Every foot steps**: its row, flickers removed, both lifts and lands. A swing or stance shorter
   than ``MIN_PHASE`` = 2 control steps (40 ms) is a flicker, not a step (checkers/_rows.py).
2. **Pairs together** (the prompt's definitions, ``prompts/_gait_definitions.j2``, paper Sec. 3.1:
   trot "the two diagonally opposite legs strike the ground at the same time", pace "the two legs on
   the same side", bound "the two front legs ... together, and the two rear legs ... together"):
   the pair's touchdowns and lift-offs lie within tau = ``TAU_S`` = 40 ms of each other
   (saytap_eval/language/constants.py). Two steps at 50 Hz is the tolerance at every T: a 20 ms slip
   inside a pair passes at T = 13 as at T = 26, a 60 ms one fails at both.
3. **Step frequency** of every foot in ``STEP_HZ`` = 1.5-5 Hz. walk-these-ways (Margolis and
   Agrawal, CoRL 2022) commands gait frequencies of 1.5-4 Hz on a robot of the A1's size (its paper
   trains 2-4 Hz); the paper's own random pattern generator (App. A), which the controller was
   trained on, paces at T = 12-14, i.e. 3.6-4.2 Hz, and the prompt's pace example steps twice in 26
   steps (3.85 Hz). The upper bound 5 Hz (a 10-step cycle) keeps those with a margin and rejects a
   "trot" cycling every 4 steps (12.5 Hz); the lower bound 1.5 Hz (a 33-step cycle) is
   walk-these-ways' slowest, below the generator's slowest trot (T = 28, 1.8 Hz).
4. **Pairs alternate** (``ALTERNATION``): the second pair's touchdowns and lift-offs follow the
   first pair's, once per cycle, by a share of the cycle in the gait's range, and always by more
   than tau (pairs within tau of each other move together: all four feet at once is a pronk):
   - trot (FL-RR then FR-RL) and pace (FL-RL then FR-RR): 20-80%, about half a cycle.
     walk-these-ways and MuJoCo Playground place the pairs half a cycle apart (trot offsets FL, FR,
     RL, RR = 0, 0.5, 0.5, 0; pace 0, 0.5, 0, 0.5). The prompt's own trot example lands the second
     diagonal 35% of a cycle after the first, its pace 31%, the generator's trots 29-50%, and the
     sinusoid prompt's pace example (the paper's Baseline 2, a hand-written fixture the expert calls
     a pace) lifts its second pair 23% of a cycle after the first. 20% is, at the generator's
     fastest pace (T = 12, 240 ms), 48 ms: just more than tau, so the range never calls pairs a
     pace that the tolerance calls together.
   - bound (front then rear): the rear pair lands and lifts more than tau after the front pair and
     at most ``BOUND_MAX_OFFSET`` = 55% of the cycle after it. walk-these-ways' bound puts the rear
     pair half a cycle after the front (0, 0, 0.5, 0.5), the prompt's example 23% after it, the
     generator 14-21%; at most 55% (half a cycle plus a margin for a one-step slip) keeps the front
     leading; a rear pair within tau of the front is a pronk, not a bound.
   Lift-offs are checked as well as touchdowns, so one pair's stance nested inside the other's
   (landing after it, lifting before it) is not alternation.
5. **Bound suspension**: all four feet in the air for at least ``BOUND_SUSPENSION`` = 25% of the
   cycle, counted in runs of at least ``MIN_PHASE`` steps (a 20 ms gap is no suspension phase), the
   share the prompt's definition names ("a long suspension phase in which all feet are off the
   ground, for example at least 25% of the cycle"; the prompt's own bound example has 31%).
6. **Velocity**: in place 0, slowly +-0.5, fast +-1.0, forward > 0, backward < 0 (checked first).
"""

from __future__ import annotations

from saytap_eval.language.checkers._rows import (
    MIN_PHASE,
    TAU_TEXT,
    all_step,
    alternate,
    frequency_in,
    row,
    suspension_share,
    together,
    touchdowns,
    velocity_is,
)
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.constants import TAU_S, TAU_STEPS

BOUND_SUSPENSION = 0.25
"""Least share of a bound's cycle with all four feet off the ground (the prompt's definition)."""
STEP_HZ = (1.5, 5.0)
"""Step frequency range of a gait, Hz (rule 3 of the module docstring)."""
BOUND_MAX_OFFSET = 0.55
"""Latest the rear pair may follow the front pair in a bound, as a share of the cycle."""

GAIT_RULES = {
    "TROT": (("FL", "RR"), ("FR", "RL"), "a trot moves diagonal legs together"),
    "PACE": (("FL", "RL"), ("FR", "RR"), "a pace moves same-side legs together"),
    "BOUND": (("FL", "FR"), ("RL", "RR"), "a bound moves the front legs together and the rear legs together"),
}
ALTERNATE_WHY = {
    "TROT": "in a trot the FL-RR pair and the FR-RL pair alternate, about half a cycle apart",
    "PACE": "in a pace the FL-RL pair and the FR-RR pair alternate, about half a cycle apart",
    "BOUND": (f"in a bound the rear pair lands and lifts more than {TAU_TEXT} and at most "
              f"{BOUND_MAX_OFFSET:.0%} of a cycle after the front pair"),
}
ALTERNATION = {"TROT": (0.2, 0.8), "PACE": (0.2, 0.8), "BOUND": (0.0, BOUND_MAX_OFFSET)}
"""Offset range of the second pair after the first, as a share of the cycle; more than tau is added
to every lower end (``offset_range``)."""


def pairs_reason(t, p1, p2, gait: str, why: str, lo: float, hi: float, alt_why: str | None = None) -> str | None:
    """Rules 1-4 for two pairs: they step, each moves together, at a gait's frequency, alternating."""
    name = gait.lower()
    for reason in (lambda: all_step(t, p1 + p2),
                   lambda: together(t, *p1, why),
                   lambda: together(t, *p2, why),
                   lambda: frequency_in(t, p1 + p2, *STEP_HZ, f"a {name} steps at {STEP_HZ[0]:g}-{STEP_HZ[1]:g} Hz"),
                   lambda: alternate(t, p1, p2, lo, hi, alt_why or ALTERNATE_WHY[gait])):
        r = reason()
        if r:
            return r
    return None


def gait_reason(t, gait: str) -> str | None:
    """None if the template is the named gait (rules 1-5 of the module docstring), else why not."""
    p1, p2, why = GAIT_RULES[gait]
    reason = pairs_reason(t, p1, p2, gait, why, *offset_range(t, gait, p1[0]))
    return reason or (_suspension(t) if gait == "BOUND" else None)


def offset_range(t, gait: str, foot: str = "FL") -> tuple[float, float]:
    """The gait's offset range (``ALTERNATION``) with its lower end raised to more than tau, in shares
    of the gait cycle (``foot``'s cycle: T over its touchdowns).

    Pair event times are means of two feet, so they fall on half steps: "more than tau" is at least
    tau plus half a step."""
    lo, hi = ALTERNATION[gait]
    cycle = t.T / max(1, len(touchdowns(row(t, foot))))
    return (max(lo, (TAU_STEPS + 0.5) / cycle), hi)


def _suspension(t) -> str | None:
    share = suspension_share(t)
    if share >= BOUND_SUSPENSION - 1e-9:
        return None
    return (f"all four feet are off the ground for {share:.0%} of the cycle: a bound needs a suspension phase "
            f"of at least {BOUND_SUSPENSION:.0%} (runs of {MIN_PHASE} steps or more)")


@checker("gait")
def check_gait(t, gait: str, velocity: float) -> Verdict:
    """A bound, trot or pace (rules in the module docstring) at exactly ``velocity``."""
    reason = velocity_is(t, velocity) or gait_reason(t, gait)
    if reason:
        return bad(reason)
    extra = f", {suspension_share(t):.0%} of the cycle in flight" if gait == "BOUND" else ""
    return ok(f"{gait.lower()} at {t.velocity:g} m/s: pairs move together (within {TAU_S * 1000:.0f} ms) "
              f"and alternate as they should{extra}")
