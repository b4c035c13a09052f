"""Row arithmetic the checkers share: phase agreement, stepping, frequency, velocity.

Templates are cyclic, so "together" means two rows agree at (nearly) every step, and
"out of phase" means they differ at a clear share of the steps.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.constants import SAYTAP_FOOT_ORDER

IN_PHASE = 0.9
"""Two feet move together when their rows agree at >= 90% of the steps (one slip in ~10)."""
OUT_OF_PHASE = 0.8
"""Two feet (or pairs) move apart when their rows agree at <= 80% of the steps (differ at >= 20%).

Lower than IN_PHASE on purpose: 80-90% is "nearly together" (a pronk with a one-step slip), which is neither."""
_EPS = 1e-6


def row(t, foot: str) -> np.ndarray:
    return t.pattern[SAYTAP_FOOT_ORDER.index(foot)]


def agreement(a: np.ndarray, b: np.ndarray) -> float:
    return float((a == b).mean())


def diff_steps(a: np.ndarray, b: np.ndarray, limit: int = 6) -> str:
    """1-based steps where two rows differ, as text ('4, 5, 9 ...')."""
    idx = (np.flatnonzero(a != b) + 1).tolist()
    more = " ..." if len(idx) > limit else ""
    return ", ".join(map(str, idx[:limit])) + more


def together(t, f1: str, f2: str, why: str) -> str | None:
    """None if f1 and f2 move together, else the reason they do not."""
    a, b = row(t, f1), row(t, f2)
    if agreement(a, b) >= IN_PHASE:
        return None
    return f"{f1} and {f2} differ at steps {diff_steps(a, b)}: {why}"


def apart(t, f1: str, f2: str, why: str) -> str | None:
    """None if f1 and f2 are clearly out of phase, else the reason."""
    a, b = row(t, f1), row(t, f2)
    if agreement(a, b) <= OUT_OF_PHASE:
        return None
    return f"{f1} and {f2} agree at {agreement(a, b):.0%} of the steps: {why}"


def steps(r: np.ndarray) -> bool:
    """A foot steps when its row both lifts (has a 0) and lands (has a 1)."""
    return bool(r.min() == 0 and r.max() == 1)


def all_step(t, feet=SAYTAP_FOOT_ORDER) -> str | None:
    still = [f for f in feet if not steps(row(t, f))]
    if not still:
        return None
    return f"{', '.join(still)} never {'lift' if len(still) > 1 else 'lifts'} and {'land' if len(still) > 1 else 'lands'}: every foot must step in this gait"


def liftoffs(r: np.ndarray) -> int:
    """Number of cyclic 1 -> 0 transitions: how many steps a foot takes per cycle."""
    return int(((r == 1) & (np.roll(r, -1) == 0)).sum())


def const(t, foot: str, value: int) -> str | None:
    r = row(t, foot)
    if (r == value).all():
        return None
    state = "on the ground" if value else "in the air"
    where = ", ".join(map(str, (np.flatnonzero(r != value) + 1).tolist()[:6]))
    return f"{foot} must stay {state} but is not at steps {where}"


def velocity_is(t, target: float) -> str | None:
    if abs(t.velocity - target) < _EPS:
        return None
    return f"velocity is {t.velocity:g} m/s but the command asks for {target:g} m/s"


def velocity_sign(t, sign: int, what: str) -> str | None:
    v = t.velocity
    okay = v > _EPS if sign > 0 else v < -_EPS if sign < 0 else abs(v) < _EPS
    return None if okay else f"velocity is {v:g} m/s but the command asks for {what}"


def first(*reasons: str | None) -> str | None:
    """The first failing reason, or None when every rule held."""
    for r in reasons:
        if r:
            return r
    return None
