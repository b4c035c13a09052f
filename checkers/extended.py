"""Checkers for the extended, vague commands 26-30 (paper Table 2).

The paper judged these by eye on the robot. Each checker is the loosest rule that still tells a
right answer from a wrong one, taken from the motion the paper observed (its Table 2, "Observed
Robot Motion"); timing rules are judge v3's events within tau = 40 ms (checkers/_rows.py):
- 26 picnic ("Jumping up and down"): a pronk or a bound, any velocity. Jumping up and down is
  the body leaving the ground: a pronk (all four feet land together and lift together, within
  tau, at a gait's step frequency, 1.5-5 Hz, with a suspension phase of at least ``MIN_PHASE`` =
  2 steps) or a bound (every rule of checkers/gaits.py, its 25% suspension included). Judge v2
  accepted only the bound, which the table's words do not say.
- 27 back off ("moving backward slowly, trotting"): negative velocity and every foot steps (a
  swing or stance shorter than 2 control steps is a flicker, not a step: checkers/_rows.py).
- 28 hot ground ("pacing fast, feet barely touching"): every foot steps and spends at most
  ``max_contact`` of the cycle on the ground.
- 29 limping rear left ("Struggling to walk, with its RL leg hardly moving"): walking, so moving:
  a forward velocity (v > 0; judge v2 also let 0 pass, i.e. standing on three legs) and the three
  other feet step; RL spends less time on the ground than each other foot.
- 30 chase ("bounding fast forward"): a bound (checkers/gaits.py, suspension included) with
  positive velocity.
"""

from __future__ import annotations

from saytap_eval.language.checkers._rows import (
    MIN_PHASE,
    TAU_TEXT,
    all_step,
    first,
    flight_runs,
    frequency_in,
    row,
    together,
    velocity_sign,
)
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.checkers.gaits import STEP_HZ, gait_reason
from saytap_eval.language.constants import SAYTAP_FOOT_ORDER


def _verdict(reason: str | None, good: str) -> Verdict:
    return bad(reason) if reason else ok(good)


def pronk_reason(t) -> str | None:
    """None if the template is a pronk: all four feet step together (events within tau) at a gait's
    step frequency, with a suspension phase of at least ``MIN_PHASE`` steps; else why not."""
    why = "a pronk moves all four feet together"
    for reason in (lambda: all_step(t),
                   lambda: first(*(together(t, "FL", f, why) for f in SAYTAP_FOOT_ORDER[1:])),
                   lambda: frequency_in(t, SAYTAP_FOOT_ORDER, *STEP_HZ,
                                        f"a pronk jumps at {STEP_HZ[0]:g}-{STEP_HZ[1]:g} Hz")):
        r = reason()
        if r:
            return r
    if not flight_runs(t):
        return (f"all four feet are never off the ground together for {MIN_PHASE} steps or more: "
                f"a pronk jumps")
    return None


@checker("picnic")
def picnic(t) -> Verdict:
    """A pronk or a bound (Table 2: "jumping up and down"), any velocity."""
    if pronk_reason(t) is None:
        return ok(f"a pronk at {t.velocity:g} m/s: all four feet land and lift together (within {TAU_TEXT}), "
                  "jumping up and down")
    bound = gait_reason(t, "BOUND")
    if bound is None:
        return ok(f"a bound at {t.velocity:g} m/s: jumping for joy")
    return bad(f"neither a pronk nor a bound (jumping up and down): as a bound, {bound}")


@checker("back_off")
def back_off(t) -> Verdict:
    """Negative velocity with every foot stepping."""
    return _verdict(first(velocity_sign(t, -1, "moving backward"), all_step(t)),
                    f"steps backward at {t.velocity:g} m/s")


@checker("hot_ground")
def hot_ground(t, max_contact: float = 0.5) -> Verdict:
    """Every foot steps and touches the ground at most ``max_contact`` of the cycle."""
    ratios = {f: float(row(t, f).mean()) for f in SAYTAP_FOOT_ORDER}
    long = [f"{f} {r:.0%}" for f, r in ratios.items() if r > max_contact]
    reason = first(all_step(t), f"feet stay down too long for a hot ground: {', '.join(long)} of the cycle "
                   f"(at most {max_contact:.0%})" if long else None)
    return _verdict(reason, "every foot steps with short contacts: " +
                    ", ".join(f"{f} {r:.0%}" for f, r in ratios.items()))


@checker("limp")
def limp(t, foot: str = "RL") -> Verdict:
    """Forward velocity, the other feet step, ``foot`` is on the ground less than every other foot."""
    ratios = {f: float(row(t, f).mean()) for f in SAYTAP_FOOT_ORDER}
    heavier = [f for f in SAYTAP_FOOT_ORDER if f != foot and ratios[f] <= ratios[foot]]
    reason = first(
        "velocity is negative: limping is not backing away" if t.velocity < -1e-6 else None,
        velocity_sign(t, +1, "walking forward (Table 2: struggling to walk)"),
        all_step(t, tuple(f for f in SAYTAP_FOOT_ORDER if f != foot)),
        f"{foot} is on the ground {ratios[foot]:.0%} of the cycle, not less than "
        f"{', '.join(f'{f} ({ratios[f]:.0%})' for f in heavier)}: a limping leg is spared" if heavier else None,
    )
    return _verdict(reason, f"{foot} touches down {ratios[foot]:.0%} of the cycle, the least of all feet")


@checker("chase")
def chase(t) -> Verdict:
    """A bound with positive velocity."""
    return _verdict(first(velocity_sign(t, +1, "running forward"), gait_reason(t, "BOUND")),
                    f"bounds forward at {t.velocity:g} m/s")
