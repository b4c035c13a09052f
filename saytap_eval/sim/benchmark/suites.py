"""Benchmark suites of templates for the controller (issue 8): ``paper`` and ``wide``.

``paper`` is the controller's original benchmark: the random pattern generator's five gaits
(paper App. A) at every velocity that makes sense, plus the prompt's three example templates,
drawn afresh for every seed. It only covers the training generator's range (T 24-28, contact
ratio 0.5-0.7, bound 0.3-0.42).

``wide`` is deterministic (seeds change only the robots' initial state) and covers what a
language model may write: trot, pace and bound at T in {10, 14, 20, 26, 30} x duty {0.4, 0.5, 0.6}
x the five velocities; the paper's example templates (its overview figure is lost; the facts
sheet's three prompt examples are the paper's own templates we have); stand still and the four
lifted-leg stands; a four-beat walk, a pronk, three-legged walks and limps (the gaits that models
write for vague commands such as 24 "walk with 3 legs" and 29 "limping rear left leg"). The
templates are built from per-foot phase offsets and duty factors (``wide.build``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from saytap_eval.language.constants import SAYTAP_FOOT_ORDER, VELOCITIES
from saytap_eval.language.generator import generate
from saytap_eval.language.interfaces.ours import EXAMPLES
from saytap_eval.language.template import Template
from saytap_eval.sim.patterns import build

SUITES = ("paper", "wide")
WIDE_T = (10, 14, 20, 26, 30)
WIDE_DUTY = (0.4, 0.5, 0.6)
MOVING = ("TROT", "PACE", "BOUND")
REAR_LEFT, REAR_RIGHT = SAYTAP_FOOT_ORDER.index("RL"), SAYTAP_FOOT_ORDER.index("RR")


@dataclass(frozen=True)
class Case:
    """One benchmark template.

    Attributes:
        family: the gait family the tables group by (TROT, ..., EXAMPLE).
        name: a readable label, unique within a suite and seed.
        T: the template's cycle length; duty: the stepping feet's contact share (None where it is not one number).
        template: the template, velocity included.
        seed: the initial-state seed (and, for ``paper``, the generator's draw).
    """

    family: str
    name: str
    T: int
    duty: float | None
    template: Template
    seed: int = 0

    @property
    def velocity(self) -> float:
        return self.template.velocity


def _examples(seed: int) -> list[Case]:
    out = []
    for ex in EXAMPLES:
        t = Template.from_rows([ex["rows"][f] for f in SAYTAP_FOOT_ORDER], ex["velocity"])
        out.append(Case("EXAMPLE", f"example: {ex['input']}", t.T, None, t, seed))
    return out


def paper_cases(seed: int) -> list[Case]:
    """The generator's gaits (one draw each per velocity, from ``default_rng(1000 + seed)``) and the examples."""
    rng = np.random.default_rng(1000 + seed)
    out = []
    for gait in MOVING:
        for v in VELOCITIES:
            t = generate(gait, rng, v)
            out.append(Case(gait, gait, t.T, round(float(t.pattern[0].mean()), 3), t, seed))
    for gait in ("STAND_STILL", "STAND_3LEGS"):
        t = generate(gait, rng, 0.0)
        out.append(Case(gait, gait, t.T, None, t, seed))
    return out + _examples(seed)


def wide_cases(seed: int) -> list[Case]:
    """The wide suite (the same templates for every seed)."""
    out = []
    for gait in MOVING:
        for T in WIDE_T:
            for duty in WIDE_DUTY:
                for v in VELOCITIES:
                    out.append(Case(gait, f"{gait} T={T} duty={duty:g}", T, duty, build(gait, T, duty, v), seed))
    out += _examples(seed)
    out.append(Case("STAND_STILL", "STAND_STILL", 26, None, build("STAND_STILL", 26, 1.0), seed))
    for k, foot in enumerate(SAYTAP_FOOT_ORDER):
        out.append(Case("STAND_3LEGS", f"STAND_3LEGS {foot} up", 26, None, build("STAND_3LEGS", 26, 1.0, foot=k), seed))
    for v in (0.0, 0.5, 1.0):
        out.append(Case("WALK", "WALK T=26 duty=0.75", 26, 0.75, build("WALK", 26, 0.75, v), seed))
        out.append(Case("PRONK", "PRONK T=20 duty=0.5", 20, 0.5, build("PRONK", 20, 0.5, v), seed))
    for foot in (REAR_RIGHT, REAR_LEFT):
        name = SAYTAP_FOOT_ORDER[foot]
        for v in (0.0, 0.5):
            out.append(Case("WALK_3LEGS", f"WALK_3LEGS {name} up T=26 duty=0.7", 26, 0.7,
                            build("WALK_3LEGS", 26, 0.7, v, foot=foot), seed))
    for v in (0.5, 1.0):
        out.append(Case("LIMP", "LIMP RL T=26 duty=0.6", 26, 0.6, build("LIMP", 26, 0.6, v, foot=REAR_LEFT), seed))
    return out


def cases(suite: str, seeds: int) -> list[Case]:
    """Every case of ``suite`` for seeds 0 .. seeds-1."""
    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; choose one of {', '.join(SUITES)}")
    make = paper_cases if suite == "paper" else wide_cases
    return [c for s in range(seeds) for c in make(s)]
