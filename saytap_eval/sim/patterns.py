"""Training distributions of contact patterns: ``paper`` (App. A) and ``wide`` (issue 9).

``wide`` is a superset of the paper's generator. The paper trains on T 24-28 and contact ratio
0.5-0.7 only, and its limitations section says a wider variety of training patterns is what would
widen the robot's skills (Sec. 6). ``wide`` keeps the paper's five gaits (drawn by the paper's own
generator a share of the time, so its range stays covered) and adds, from per-foot phase offsets
and duty factors (the convention of walk-these-ways and MuJoCo Playground's gait tables):

- trot, pace and bound at cycle lengths T 10-30 and contact ratios 0.3-0.8 (bound 0.25-0.6, its
  rear pair shifted by between half its stance and half the cycle, so some bounds have a
  suspension phase and some do not);
- pronk (all feet together), a four-beat lateral-sequence walk (offsets 0, 0.5, 0.75, 0.25), a
  three-legged walk (one foot held up, the other three stepping a third of a cycle apart), a limp
  (a trot or walk in which one foot's stance is 40-70% of the others'), and lifted-leg stands;
- per-foot phase jitter of up to +-0.05 cycles on the stepping families.

Families are sampled so that none starves: each new draw takes the family with the fewest robots
currently assigned to it (as the paper balances its five gaits, App. C.2), relative to its target
share (``family_weights``: equal, unless ``SimConfig.paper_share`` gives the ``PAPER`` family more).
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import VELOCITIES
from saytap_eval.language.generator import generate
from saytap_eval.language.template import Template

# Per-foot phase offsets (fraction of the cycle), SayTap order FL, FR, RL, RR.
OFFSETS = {"TROT": (0.0, 0.5, 0.5, 0.0), "PACE": (0.0, 0.5, 0.0, 0.5), "PRONK": (0.0, 0.0, 0.0, 0.0),
           "WALK": (0.0, 0.5, 0.75, 0.25)}
PAPER_FAMILIES = ("BOUND", "TROT", "PACE", "STAND_STILL", "STAND_3LEGS")
WIDE_FAMILIES = PAPER_FAMILIES + ("PRONK", "WALK", "WALK_3LEGS", "LIMP", "PAPER")
UNSTABLE_FAMILIES = ("BOUND", "PRONK")
"""Families whose body must pitch or heave: r5/r6 (roll-pitch rate, vertical velocity) do not apply (App. B)."""
STANDS = ("STAND_STILL", "STAND_3LEGS")
DISTRIBUTIONS = ("paper", "wide")


def phase_pattern(T: int, offsets, duties) -> np.ndarray:
    """(4, T) contacts: foot f is down for round(duty_f * T) steps from step round(offset_f * T), cyclically.

    Each row keeps at least one stance and one swing step unless its duty is 0 or 1.
    """
    rows = []
    for off, d in zip(offsets, duties):
        if 0 < d < 1:
            ones = int(np.clip(round(d * T), 1, T - 1))
            start = int(round((off % 1.0) * T)) % T
            row = np.zeros(T, dtype=np.uint8)
            row[(start + np.arange(ones)) % T] = 1
        elif d >= 1:
            row = np.ones(T, dtype=np.uint8)
        else:
            row = np.zeros(T, dtype=np.uint8)
        rows.append(row)
    return np.stack(rows)


def build(family: str, T: int, duty: float, velocity: float = 0.0, foot: int = 0, rear_shift: float = 0.5,
          jitter=(0.0, 0.0, 0.0, 0.0), limp_scale: float = 0.5) -> Template:
    """A deterministic template of one family.

    Args:
        family: TROT, PACE, BOUND, PRONK, WALK, WALK_3LEGS, LIMP, STAND_STILL or STAND_3LEGS.
        T: cycle length in control steps; duty: share of the cycle each stepping foot is down.
        foot: the lifted (WALK_3LEGS, STAND_3LEGS) or limping (LIMP) foot, SayTap row index.
        rear_shift: BOUND's rear-pair offset in cycles; jitter: per-foot offset noise in cycles.
        limp_scale: LIMP's stance of the limping foot relative to the others.
    """
    f = family.upper()
    duties = [duty] * 4
    if f == "STAND_STILL":
        return Template(np.ones((4, T), dtype=np.uint8), velocity)
    if f == "STAND_3LEGS":
        pat = np.ones((4, T), dtype=np.uint8)
        pat[foot] = 0
        return Template(pat, velocity)
    if f in OFFSETS:
        offsets = OFFSETS[f]
    elif f == "BOUND":
        offsets = (0.0, 0.0, rear_shift, rear_shift)
    elif f == "WALK_3LEGS":
        others = [i for i in range(4) if i != foot]
        offsets = [0.0] * 4
        for k, i in enumerate(others):
            offsets[i] = k / 3.0
        duties[foot] = 0.0
    elif f == "LIMP":
        offsets = OFFSETS["TROT"]
        duties[foot] = duty * limp_scale
    else:
        raise ValueError(f"unknown family {family!r}; choose one of {', '.join(WIDE_FAMILIES)}")
    offsets = [o + j for o, j in zip(offsets, jitter)]
    return Template(phase_pattern(T, offsets, duties), velocity)


def sample(family: str, rng: np.random.Generator) -> Template:
    """One random template of ``family`` from the ``wide`` ranges (velocity included)."""
    f = family.upper()
    v = 0.0 if f in STANDS else float(rng.choice(VELOCITIES))
    if f == "PAPER":
        g = PAPER_FAMILIES[int(rng.integers(0, len(PAPER_FAMILIES)))]
        return generate(g, rng, 0.0 if g in STANDS else v)
    if f in STANDS:
        return build(f, int(rng.integers(10, 31)), 1.0, 0.0, foot=int(rng.integers(0, 4)))
    T = int(rng.integers(10, 31))
    jitter = tuple(rng.uniform(-0.05, 0.05, 4)) if rng.random() < 0.5 else (0.0,) * 4
    if f == "BOUND":
        duty = float(rng.uniform(0.25, 0.6))
        return build(f, T, duty, v, rear_shift=float(rng.uniform(0.5 * duty, 0.5)))
    if f in ("WALK", "WALK_3LEGS"):
        return build(f, T, float(rng.uniform(0.55, 0.8)), v, foot=int(rng.integers(0, 4)), jitter=jitter)
    if f == "LIMP":
        return build(f, T, float(rng.uniform(0.4, 0.8)), v, foot=int(rng.integers(0, 4)),
                     limp_scale=float(rng.uniform(0.4, 0.7)), jitter=jitter)
    return build(f, T, float(rng.uniform(0.3, 0.8)), v, jitter=jitter)


def families(distribution: str) -> tuple[str, ...]:
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"unknown distribution {distribution!r}; choose one of {', '.join(DISTRIBUTIONS)}")
    return PAPER_FAMILIES if distribution == "paper" else WIDE_FAMILIES


MAX_BOOST = 20.0
"""The largest factor ``family_weights`` multiplies a family's share by (``SimConfig.family_boost``)."""


def family_weights(distribution: str, paper_share: float | None = None, boost=()) -> np.ndarray:
    """Target share of each family of ``families(distribution)``: equal, or ``PAPER`` at ``paper_share``;
    then each (family, factor) of ``boost`` multiplies its family's share, and the shares are renormalized."""
    fams = families(distribution)
    if paper_share is None:
        w = np.full(len(fams), 1.0 / len(fams))
    elif "PAPER" not in fams:
        raise ValueError(f"paper_share applies to the wide distribution only, not {distribution!r}")
    else:
        w = np.full(len(fams), (1.0 - paper_share) / (len(fams) - 1))
        w[fams.index("PAPER")] = paper_share
    for family, factor in boost:
        if family not in fams:
            raise ValueError(f"family_boost: no family {family!r} in the {distribution} distribution; "
                             f"choose from {', '.join(fams)}")
        if not (isinstance(factor, (int, float)) and 0.0 < factor <= MAX_BOOST):
            raise ValueError(f"family_boost: {family}'s factor must be in (0, {MAX_BOOST:g}], got {factor!r}")
        w[fams.index(family)] *= factor
    return w / w.sum()


def draw(distribution: str, family: str, rng: np.random.Generator) -> Template:
    """A training template: the paper's generator (App. A) for ``paper``, ``sample`` for ``wide``."""
    if distribution == "paper":
        v = 0.0 if family in STANDS else float(rng.choice(VELOCITIES))
        return generate(family, rng, v)
    return sample(family, rng)
