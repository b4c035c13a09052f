"""Row arithmetic the checkers share: phase agreement, stepping, frequency, velocity.

Templates are cyclic, so "together" means two rows agree at (nearly) every step, and
"out of phase" means they differ at a clear share of the steps.

A step phase (a swing or a stance) lasts at least ``MIN_PHASE`` control steps (40 ms at 50 Hz):
a shorter run of 0s or 1s is a flicker, not a step. Stepping, step counts and touchdowns are
read from the row with its flickers removed (``debounce``); agreement between rows is read from
the rows as written.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import SAYTAP_FOOT_ORDER

IN_PHASE = 0.9
"""Two feet move together when their rows agree at >= 90% of the steps (one slip in ~10)."""
OUT_OF_PHASE = 0.8
"""Two feet (or pairs) move apart when their rows agree at <= 80% of the steps (differ at >= 20%).

Lower than IN_PHASE on purpose: 80-90% is "nearly together" (a pronk with a one-step slip), which is neither."""
MIN_PHASE = 2
"""Shortest swing or stance that counts as a step: 2 control steps = 40 ms at 50 Hz (issue 12).

One 20 ms column cannot lift a foot and put it down again on a real robot, and the controller's
5-step window would see it as noise; counting it let a one-column blip pass as a faster leg."""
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


def runs(r: np.ndarray) -> list[tuple[int, int, int]]:
    """Cyclic runs of equal values as (value, start index, length); one run when the row is constant."""
    r = np.asarray(r)
    T = len(r)
    change = np.flatnonzero(r != np.roll(r, 1))  # indices where a new run starts (cyclically)
    if change.size == 0:
        return [(int(r[0]), 0, T)]
    starts = change.tolist()
    return [(int(r[a]), a, (starts[(k + 1) % len(starts)] - a) % T or T) for k, a in enumerate(starts)]


def debounce(r: np.ndarray, min_len: int = MIN_PHASE) -> np.ndarray:
    """The row with every flicker (a cyclic run shorter than ``min_len``) flipped into its neighbours.

    The earliest shortest flicker goes first, so the result is deterministic; a row that only
    flickers (``0101...``) ends constant, i.e. it does not step at all.
    """
    r = np.array(r, dtype=np.uint8)
    while True:
        rl = runs(r)
        short = [x for x in rl if x[2] < min_len]
        if len(rl) <= 1 or not short:
            return r
        value, start, length = min(short, key=lambda x: (x[2], x[1]))
        r[(start + np.arange(length)) % len(r)] = 1 - value


def steps(r: np.ndarray) -> bool:
    """A foot steps when its row, flickers removed, both lifts (has a 0) and lands (has a 1)."""
    d = debounce(r)
    return bool(d.min() == 0 and d.max() == 1)


def all_step(t, feet=SAYTAP_FOOT_ORDER) -> str | None:
    still = [f for f in feet if not steps(row(t, f))]
    if not still:
        return None
    lift, land = ("lift", "land") if len(still) > 1 else ("lifts", "lands")
    return f"{', '.join(still)} never {lift} and {land}: every foot must step in this gait"


def liftoffs(r: np.ndarray) -> int:
    """Steps a foot takes per cycle: cyclic 1 -> 0 transitions of the row with flickers removed."""
    d = debounce(r)
    return int(((d == 1) & (np.roll(d, -1) == 0)).sum())


def touchdowns(r: np.ndarray) -> list[int]:
    """0-based steps at which the foot lands (cyclic 0 -> 1 transitions), flickers removed."""
    d = debounce(r)
    return np.flatnonzero((d == 1) & (np.roll(d, 1) == 0)).tolist()


def same_step_count(t, feet, why: str) -> str | None:
    """None if every foot in ``feet`` takes the same number of steps per cycle, else the counts."""
    counts = {f: liftoffs(row(t, f)) for f in feet}
    if len(set(counts.values())) == 1:
        return None
    return f"steps per cycle differ ({', '.join(f'{f} {n}' for f, n in counts.items())}): {why}"


def interleaved(t, f1: str, f2: str, why: str) -> str | None:
    """None if the touchdowns of f1 and f2 alternate around the cycle (f1, f2, f1, f2, ...).

    Two touchdowns at the same step, or two of one foot with none of the other between them,
    break the alternation.
    """
    a, b = touchdowns(row(t, f1)), touchdowns(row(t, f2))
    both = sorted([(i, f1) for i in a] + [(i, f2) for i in b])
    same = sorted(set(a) & set(b))
    if same:
        return f"{f1} and {f2} land at the same step {same[0] + 1}: {why}"
    order = [f for _, f in both]
    if len(a) != len(b) or any(order[k] == order[(k + 1) % len(order)] for k in range(len(order))):
        seq = ", ".join(f"{f}@{i + 1}" for i, f in both[:8])
        return f"touchdowns of {f1} and {f2} do not alternate ({seq}): {why}"
    return None


def suspension_share(t, min_len: int = MIN_PHASE) -> float:
    """Share of the cycle in flight: all-zero columns in cyclic runs of at least ``min_len`` steps."""
    flight = (t.pattern.sum(axis=0) == 0).astype(np.uint8)
    return sum(length for value, _, length in runs(flight) if value == 1 and length >= min_len) / t.T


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
