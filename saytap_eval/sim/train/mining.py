"""Hard draws for distillation (issue 20): the training templates the current student falls on.

DAgger relabels the states the student visits (Ross et al. 2011), but it visits them in proportion to
how often the training distribution draws their templates. A region the student cannot walk yet and
the distribution seldom draws stays rare in the aggregated data however many rounds run: on
2026-12-24 the student ``-dfp4-ftpc`` fell on 11 of 15 forward bounds at 1 m/s whose front and rear
pairs land close together (T 22-28, duty 0.3-0.4, the rear pair a quarter cycle or less behind: a
flight of about a third of the cycle) that its teacher and v4 walk without a fall; the wide
distribution draws about 1 in 230 of its bounds there.

Before a round, :func:`screen` walks the current student on ``draws`` fresh training draws (the
distribution's families at their shares, nominal robot, one episode each) and keeps, by family, the
templates it fell on (a family with at least ``MIN_POOL`` of them); the round's environments then
give a new episode one of them with probability ``DistillConfig.mine_share`` (``A1Env.mix_in``),
with the robot's dynamics, pushes and initial state randomized as for any draw. The teacher labels
those episodes as every other one. The screen uses the training distribution only, never the
replayed answers or a card's suites.

A second pool, ``stress`` (:func:`stress_template`, fine-tunes only), screens templates the training
distribution never draws: any cycle length from 4 to 48 steps, each foot's stance one arc of any
length and offset or none or all of the cycle, and moving stands. They hold what language models
write and no gait generator does (a step with one foot down, long flights of all four feet, a foot
or two never down, all feet down at 1 m/s), which a faithful follower often cannot survive; the
pool is there to teach a student to stay up where it cannot follow (the way PPO's v4 survives
them). Measured once (2026-12-24, ``bench/RESULTS.md``): 170 iterations with 30% of the episodes
from it did not (more replay falls, not fewer). The kinds were chosen after reading where students
fell on the replayed answers; the draws are random, none is a replayed template.

mujoco and torch are imported where the screen runs (the student's rollout), not at import.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from saytap_eval.language.constants import VELOCITIES
from saytap_eval.language.template import Template
from saytap_eval.sim import patterns
from saytap_eval.sim.config import SimConfig


def _families(sim: SimConfig, n: int, rng: np.random.Generator) -> list[str]:
    """``n`` families of ``sim``'s distribution, each at its share (``family_weights``)."""
    fams = patterns.families(sim.distribution)
    w = patterns.family_weights(sim.distribution, sim.paper_share, sim.family_boost)
    return [fams[g] for g in rng.choice(len(fams), size=n, p=w)]


def draws_for(sim: SimConfig, n: int, seed: int) -> tuple[list[str], list[Template]]:
    """``n`` training draws of ``sim``'s distribution, each family at its share (``family_weights``)."""
    rng = np.random.default_rng([seed, 17])
    families = _families(sim, n, rng)
    return families, [patterns.draw(sim.distribution, f, rng) for f in families]


POOLS = ("training", "stress")
"""What a screen walks: the training distribution's draws, or the stress draws."""
STRESS_T = (4, 48)
STRESS_STANDS = 0.1  # the share of stress draws that are moving stands (all feet down)
STRESS_NEVER = STRESS_ALWAYS = 0.1  # per foot: never down / always down


def stress_template(rng: np.random.Generator) -> Template:
    """One stress draw: T uniform in ``STRESS_T``, a velocity of ``VELOCITIES``; a moving stand with
    probability ``STRESS_STANDS``, else per foot no stance, a stance all cycle, or one stance arc of
    1..T-1 steps at any offset."""
    T = int(rng.integers(STRESS_T[0], STRESS_T[1] + 1))
    v = float(rng.choice(VELOCITIES))
    p = np.ones((4, T), dtype=np.uint8)
    if rng.random() >= STRESS_STANDS:
        for foot in range(4):
            u = rng.random()
            if u < STRESS_NEVER:
                p[foot] = 0
            elif u >= STRESS_NEVER + STRESS_ALWAYS:
                arc, start = int(rng.integers(1, T)), int(rng.integers(0, T))
                p[foot] = np.isin((np.arange(T) - start) % T, np.arange(arc))
    return Template(p, v)


def stress_draws(sim: SimConfig, n: int, seed: int) -> tuple[list[str], list[Template]]:
    """``n`` stress draws, each given a family of ``sim``'s distribution at its share (the family whose
    episodes may get it: ``A1Env.mix_in`` keeps the families' balance)."""
    rng = np.random.default_rng([seed, 19])
    families = _families(sim, n, rng)
    return families, [stress_template(rng) for _ in families]


MAX_DRAWS = 10**5
"""The most draws one screen walks (``DistillConfig.mine_draws``, ``FinetuneConfig.mine_draws``)."""


def check(share: float, draws: int, pool: str = "training") -> None:
    """A ValueError unless ``share`` is in [0, 1], ``draws`` a whole number in 1..``MAX_DRAWS`` and
    ``pool`` one of ``POOLS`` (the rule of ``DistillConfig`` and ``FinetuneConfig`` alike)."""
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"mine_share must be a share in [0, 1], got {share!r}")
    if draws != int(draws) or not 1 <= draws <= MAX_DRAWS:
        raise ValueError(f"mine_draws must be 1..{MAX_DRAWS} templates, got {draws!r}")
    check_pool(pool)


def check_pool(pool: str) -> None:
    """A ValueError unless ``pool`` is one of ``POOLS``."""
    if pool not in POOLS:
        raise ValueError(f"mine_pool must be one of {', '.join(POOLS)}, got {pool!r}")


MIN_POOL = 5
"""A family needs at least this many hard draws to get any (``by_family``): with fewer, its share of
the round's episodes would go to one or two templates, a weight no single failure has earned."""


def by_family(families: list[str], templates: list[Template], fell) -> dict[str, list[Template]]:
    """The templates whose ``fell`` is true, grouped by their family; a family with fewer than
    ``MIN_POOL`` of them is left out."""
    out: dict[str, list[Template]] = {}
    for f, t, down in zip(families, templates, np.asarray(fell, dtype=bool)):
        if down:
            out.setdefault(f, []).append(t)
    return {f: ts for f, ts in out.items() if len(ts) >= MIN_POOL}


def screen(student: Path, sim: SimConfig, n: int, seed: int, pool: str = "training") -> dict[str, list[Template]]:
    """The draws of :func:`draws_for` (``pool`` "stress": :func:`stress_draws`) that the student (a
    ``policy.pt``, its envelope ignored) falls on, by family: one episode (``sim.episode_steps``)
    each on the nominal robot, all in one batch (``sim.rollout.rollout``)."""
    check_pool(pool)
    from saytap_eval.sim.a1 import CONTROL_DT
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import rollout

    families, templates = (stress_draws if pool == "stress" else draws_for)(sim, n, seed)
    raw = rollout(templates, MLPPolicy(student, envelope=False), sim.episode_steps * CONTROL_DT, seed)
    return by_family(families, templates, raw["status"] != "ok")


def describe(pool: dict[str, list[Template]]) -> str:
    """``BOUND 12, PRONK 9`` (most first), or ``none``."""
    parts = sorted(pool.items(), key=lambda kv: (-len(kv[1]), kv[0]))
    return ", ".join(f"{f} {len(ts)}" for f, ts in parts) or "none"


def said(found: dict[str, list[Template]], draws: int, pool: str = "training") -> str:
    """What a screen found, for a run's log: ``the student fell on BOUND 12, PRONK 9 of 1600 screened
    draws`` (``stress draws`` for that pool)."""
    return f"the student fell on {describe(found)} of {draws} screened {'stress ' if pool == 'stress' else ''}draws"
