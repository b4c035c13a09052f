"""Checkers for the extended, vague commands 26-30 (paper Table 2).

The paper judged these by eye on the robot. Each checker is the loosest rule that still tells a
right answer from a wrong one, taken from the motion the paper observed:
- 26 picnic ("jumping up and down"): a bound (every rule of checkers/gaits.py, its suspension
  phase of at least 25% of the cycle included), any velocity.
- 27 back off ("moving backward slowly, trotting"): negative velocity and every foot steps (a
  swing or stance shorter than 2 control steps is a flicker, not a step: checkers/_rows.py).
- 28 hot ground ("pacing fast, feet barely touching"): every foot steps and spends at most
  ``max_contact`` of the cycle on the ground.
- 29 limping rear left ("RL leg hardly moving"): RL spends less time on the ground than each
  other foot, and the robot does not go backward.
- 30 chase ("bounding fast forward"): a bound (checkers/gaits.py, suspension included) with
  positive velocity.
"""

from __future__ import annotations

from saytap_eval.language.checkers._rows import all_step, first, row, velocity_sign
from saytap_eval.language.checkers.base import Verdict, bad, checker, ok
from saytap_eval.language.checkers.gaits import gait_reason
from saytap_eval.language.constants import SAYTAP_FOOT_ORDER


def _verdict(reason: str | None, good: str) -> Verdict:
    return bad(reason) if reason else ok(good)


@checker("picnic")
def picnic(t) -> Verdict:
    """Any bound: the happy, jumping gait."""
    return _verdict(gait_reason(t, "BOUND"), f"a bound at {t.velocity:g} m/s: jumping for joy")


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
    """``foot`` is on the ground less than every other foot; velocity not negative."""
    ratios = {f: float(row(t, f).mean()) for f in SAYTAP_FOOT_ORDER}
    heavier = [f for f in SAYTAP_FOOT_ORDER if f != foot and ratios[f] <= ratios[foot]]
    reason = first(
        "velocity is negative: limping is not backing away" if t.velocity < -1e-6 else None,
        f"{foot} is on the ground {ratios[foot]:.0%} of the cycle, not less than "
        f"{', '.join(f'{f} ({ratios[f]:.0%})' for f in heavier)}: a limping leg is spared" if heavier else None,
    )
    return _verdict(reason, f"{foot} touches down {ratios[foot]:.0%} of the cycle, the least of all feet")


@checker("chase")
def chase(t) -> Verdict:
    """A bound with positive velocity."""
    return _verdict(first(velocity_sign(t, +1, "running forward"), gait_reason(t, "BOUND")),
                    f"bounds forward at {t.velocity:g} m/s")
