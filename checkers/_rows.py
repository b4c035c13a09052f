"""Row arithmetic the checkers share: events in time, togetherness, phase offsets, frequency, velocity.

Judge v3 (issue 21) states every timing rule on a foot's **events** and their times, in seconds,
not in shares of the cycle length T, so the same gait gets the same verdict at every T:

- A step phase (a swing or a stance) lasts at least ``MIN_PHASE`` control steps (40 ms at 50 Hz):
  a shorter run of 0s or 1s is a flicker, not a step. Events are read from the row with its
  flickers removed (``debounce``): a **touchdown** is a cyclic 0 -> 1 transition, a **lift-off** a
  1 -> 0 transition. The same minimum applies to every phase a rule counts, a suspension phase
  (all four feet in the air) included.
- **Together**: two feet move together when they have the same events and each touchdown and each
  lift-off of one lies within ``TAU_S`` (40 ms, ``TAU_STEPS`` = 2 control steps;
  saytap_eval/language/constants.py) of the other's. Two rows that never change are together
  when they are equal.
- **Phase offset**: the offset of pair B after pair A is, for each of A's cycles (from one of A's
  touchdowns to the next), the time from A's touchdown to B's next touchdown as a share of that
  cycle; the same for lift-offs. A pair's event time is the mean of its two feet's (they are within
  tau). Two pairs **alternate** in a gait when B has exactly one touchdown and one lift-off in each of
  A's cycles and every touchdown and lift-off offset lies in the gait's documented range
  (checkers/gaits.py). Checking lift-offs as well as touchdowns is what rejects one pair's stance
  nested inside the other's: B lands after A but lifts before A does.
- **Step frequency**: cycles per second of a foot, ``touchdowns * 50 / T`` Hz.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ, SAYTAP_FOOT_ORDER, TAU_S, TAU_STEPS

MIN_PHASE = 2
"""Shortest swing, stance or suspension that counts as a phase: 2 control steps = 40 ms at 50 Hz (issue 12).

One 20 ms column cannot lift a foot and put it down again on a real robot, and the controller's
5-step window would see it as noise; counting it let a one-column blip pass as a faster leg."""
_EPS = 1e-6


def ms(steps: float) -> str:
    """Control steps as milliseconds, for reasons ('40 ms')."""
    return f"{steps * 1000 / CONTROL_HZ:.0f} ms"


TAU_TEXT = f"tau = {TAU_S * 1000:.0f} ms"
"""How every reason that uses the tolerance names it."""


def row(t, foot: str) -> np.ndarray:
    return t.pattern[SAYTAP_FOOT_ORDER.index(foot)]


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


def touchdowns(r: np.ndarray) -> list[int]:
    """0-based steps at which the foot lands (cyclic 0 -> 1 transitions), flickers removed."""
    d = debounce(r)
    return np.flatnonzero((d == 1) & (np.roll(d, 1) == 0)).tolist()


def liftoff_steps(r: np.ndarray) -> list[int]:
    """0-based steps at which the foot is first in the air (cyclic 1 -> 0 transitions), flickers removed."""
    d = debounce(r)
    return np.flatnonzero((d == 0) & (np.roll(d, 1) == 1)).tolist()


def liftoffs(r: np.ndarray) -> int:
    """Steps a foot takes per cycle: its lift-offs, flickers removed."""
    return len(liftoff_steps(r))


def cyc(d: float, T: int) -> float:
    """A signed cyclic difference folded into [-T/2, T/2)."""
    return (d + T / 2) % T - T / 2


def _gap(a: list[int], b: list[int], T: int) -> tuple[float, int, int] | None:
    """The largest distance (steps) from an event of one list to the nearest of the other, with the pair;
    None when both are empty."""
    worst = None
    for xs, ys, flip in ((a, b, False), (b, a, True)):
        for x in xs:
            y = min(ys, key=lambda y: abs(cyc(y - x, T)))
            g = abs(cyc(y - x, T))
            if worst is None or g > worst[0]:
                worst = (g, y, x) if flip else (g, x, y)
    return worst


def _at(i: int) -> str:
    return f"step {i + 1}"


def together(t, f1: str, f2: str, why: str) -> str | None:
    """None if f1 and f2 move together (same events, each within tau of the other's), else why not."""
    a, b = row(t, f1), row(t, f2)
    T = t.T
    if not steps(a) and not steps(b):
        return None if debounce(a)[0] == debounce(b)[0] else f"{f1} and {f2} never change and differ: {why}"
    for name, ev in (("land", touchdowns), ("lift off", liftoff_steps)):
        ea, eb = ev(a), ev(b)
        if len(ea) != len(eb):
            return (f"{f1} and {f2} do not move together: {f1} {name}s {len(ea)} times per cycle and "
                    f"{f2} {len(eb)} times: {why}")
        g, x, y = _gap(ea, eb, T)
        if g > TAU_STEPS:
            return (f"{f1} and {f2} do not {name} together: {f1} at {_at(x)}, {f2} at {_at(y)}, "
                    f"{ms(g)} apart (more than {TAU_TEXT}): {why}")
    return None


def pair_events(t, pair: tuple[str, str], kind: str) -> list[float]:
    """A pair's event times (``touchdown`` or ``liftoff``), each the mean of its two feet's matched events.

    Call only for a pair that moves together (``together`` is None): then its events match one to one.
    """
    ev = touchdowns if kind == "touchdown" else liftoff_steps
    a, b = ev(row(t, pair[0])), ev(row(t, pair[1]))
    out = []
    for x in a:
        y = min(b, key=lambda y: abs(cyc(y - x, t.T)))
        out.append((x + cyc(y - x, t.T) / 2) % t.T)
    return sorted(out)


def offsets(first: list[float], second: list[float], T: int) -> list[float] | None:
    """For each cycle of ``first`` (one event to its next), the share of that cycle from the event to the
    one event of ``second`` inside it; None unless every cycle holds exactly one event of ``second``."""
    if not first or len(first) != len(second):
        return None
    out = []
    for k, x in enumerate(first):
        nxt = first[(k + 1) % len(first)]
        span = (nxt - x) % T or T
        inside = [(y - x) % T for y in second if 0 < (y - x) % T < span]
        if len(inside) != 1:
            return None
        out.append(inside[0] / span)
    return out


def alternate(t, p1: tuple[str, str], p2: tuple[str, str], lo: float, hi: float, why: str) -> str | None:
    """None if pair p2's touchdowns and lift-offs follow p1's by an offset in [lo, hi] of each cycle.

    Both pairs must move together already. A pair whose stance lies inside the other pair's stance
    (landing after it and lifting before it) fails with its own reason.
    """
    n1, n2 = "-".join(p1), "-".join(p2)
    found = {}
    for kind in ("touchdown", "liftoff"):
        a, b = pair_events(t, p1, kind), pair_events(t, p2, kind)
        off = offsets(a, b, t.T)
        if off is None:
            verb = "land" if kind == "touchdown" else "lift off"
            near = min(((abs(cyc(y - x, t.T)), x, y) for x in a for y in b), default=None)
            if len(a) == len(b) and near is not None and near[0] <= TAU_STEPS:
                g, x, y = near
                return (f"the {n1} and {n2} pairs {verb} together (steps {x + 1:g} and {y + 1:g}, {ms(g)} apart, "
                        f"within {TAU_TEXT}), so they do not alternate: {why}")
            return (f"the {n1} and {n2} pairs do not alternate: their {kind}s do not take turns "
                    f"({len(a)} and {len(b)} per cycle): {why}")
        found[kind] = off
    if _nested(t, p1, p2) or _nested(t, p2, p1):
        inner, outer = (n2, n1) if _nested(t, p1, p2) else (n1, n2)
        return f"the {inner} pair's stance lies inside the {outer} pair's stance: that is not alternation ({why})"
    for kind, off in found.items():
        bad = [o for o in off if not lo - _EPS <= o <= hi + _EPS]
        if bad:
            return (f"the {n2} pair's {kind} follows the {n1} pair's by {bad[0]:.0%} of the cycle, "
                    f"outside {lo:.0%}-{hi:.0%}: {why}")
    return None


def _nested(t, outer: tuple[str, str], inner: tuple[str, str]) -> bool:
    """Every stance of ``inner`` (its first foot, flickers removed) lies inside a stance of ``outer``."""
    o, i = debounce(row(t, outer[0])), debounce(row(t, inner[0]))
    if not (steps(o) and steps(i)):
        return False
    return bool(((i == 1) <= (o == 1)).all())


def frequency_hz(t, foot: str) -> float:
    """Step frequency of a foot in Hz: its touchdowns per cycle over the cycle's duration."""
    return len(touchdowns(row(t, foot))) * CONTROL_HZ / t.T


def frequency_in(t, feet, lo: float, hi: float, why: str) -> str | None:
    """None if every foot of ``feet`` steps at a frequency in [lo, hi] Hz, else the first that does not."""
    for f in feet:
        hz = frequency_hz(t, f)
        if not lo - _EPS <= hz <= hi + _EPS:
            n = len(touchdowns(row(t, f)))
            return (f"{f} steps at {hz:.2f} Hz ({n} step{'s' if n != 1 else ''} in {t.T} steps of 20 ms), "
                    f"outside {lo:g}-{hi:g} Hz: {why}")
    return None


def flight_runs(t, min_len: int = MIN_PHASE) -> list[tuple[int, int]]:
    """Suspension phases: cyclic runs of all-zero columns of at least ``min_len`` steps, as (start, length)."""
    flight = (t.pattern.sum(axis=0) == 0).astype(np.uint8)
    return [(s, n) for v, s, n in runs(flight) if v == 1 and n >= min_len]


def suspension_share(t, min_len: int = MIN_PHASE) -> float:
    """Share of the cycle in flight: all-zero columns in cyclic runs of at least ``min_len`` steps."""
    return sum(n for _, n in flight_runs(t, min_len)) / t.T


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
