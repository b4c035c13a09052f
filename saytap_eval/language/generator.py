"""The random pattern generator of the paper's appendix A.

Used by Baseline 1 (the LLM picks a gait, this builds the template) and by controller training.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import GAITS
from saytap_eval.language.template import Template


def _row(T: int, ones: int, start: int) -> np.ndarray:
    row = np.zeros(T, dtype=np.uint8)
    row[(start + np.arange(ones)) % T] = 1
    return row


def generate(gait: str, rng: np.random.Generator, velocity: float = 0.0) -> Template:
    """Sample a template for one of the five gaits (paper App. A, steps 1-4).

    Step 1 samples T in [24, 28]; step 2 a contact ratio r in [0.5, 0.7]; step 3 scales r by 0.6
    for BOUND and halves T for PACE; step 4 places the ones: BOUND front rows at the start and
    rear rows shifted right by 0.5*T*r; PACE ones at the start of FL/RL and at the end of FR/RR;
    TROT ones at the start of FL/RR and at the end of FR/RL. STAND_STILL is all ones;
    STAND_3LEGS zeroes one random row.

    Args:
        gait: one of BOUND, TROT, PACE, STAND_STILL, STAND_3LEGS (case-insensitive).
        rng: the numpy Generator that makes the draw deterministic.
        velocity: the velocity to attach to the template.
    """
    g = gait.upper()
    if g not in GAITS:
        raise ValueError(f"unknown gait {gait!r}; choose one of {', '.join(GAITS)}")
    T = int(rng.integers(24, 29))
    r = float(rng.uniform(0.5, 0.7))
    if g == "BOUND":
        r *= 0.6
    if g == "PACE":
        T = T // 2
    ones = max(1, min(T - 1, int(round(T * r))))
    if g == "STAND_STILL":
        pat = np.ones((4, T), dtype=np.uint8)
    elif g == "STAND_3LEGS":
        pat = np.ones((4, T), dtype=np.uint8)
        pat[int(rng.integers(0, 4))] = 0
    elif g == "BOUND":
        front = _row(T, ones, 0)
        rear = _row(T, ones, int(round(0.5 * T * r)))
        pat = np.stack([front, front, rear, rear])
    elif g == "PACE":
        start, end = _row(T, ones, 0), _row(T, ones, T - ones)
        pat = np.stack([start, end, start, end])  # FL, FR, RL, RR
    else:  # TROT
        start, end = _row(T, ones, 0), _row(T, ones, T - ones)
        pat = np.stack([start, end, end, start])
    return Template(pat, velocity)


def generate_seeded(gait: str, seed: int, velocity: float = 0.0) -> Template:
    """Convenience wrapper: a fresh Generator from an integer seed."""
    return generate(gait, np.random.default_rng(seed), velocity)
