"""Domain constants shared by every part of the toolkit.

Foot order is the classic trap of this field: SayTap templates list rows FL, FR, RL, RR
(paper Sec. 3), while MuJoCo Menagerie and Unitree's SDK order legs FR, FL, RR, RL.
Each order has one named constant here and code converts between them explicitly.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

SAYTAP_FOOT_ORDER: tuple[str, ...] = ("FL", "FR", "RL", "RR")
MENAGERIE_FOOT_ORDER: tuple[str, ...] = ("FR", "FL", "RR", "RL")

CONTROL_HZ: int = 50
"""Policy rate (paper App. C.1); one template column is one control step."""

VELOCITIES: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
"""The discretised forward velocities the LLM may choose from (paper Sec. 3.1)."""

WINDOW: int = 5
"""L_w, the cyclic sliding window of desired contacts the controller sees (paper Sec. 3)."""

TAU_S: float = 0.04
"""The judge's timing tolerance (issue 21): two events (touchdowns, lift-offs) "happen together" when
they lie within TAU_S seconds of each other, i.e. two control steps at 50 Hz. One constant for the
model's templates and for the realized motion (saytap_eval/language/realized.py); the judge's
version hashes this file, so changing it changes the judge's identity."""
TAU_STEPS: int = int(round(TAU_S * CONTROL_HZ))
"""TAU_S in control steps (2)."""

MAX_T: int = 200
GAITS: tuple[str, ...] = ("BOUND", "TROT", "PACE", "STAND_STILL", "STAND_3LEGS")

# Index i of the Menagerie order holds the SayTap row SAYTAP_TO_MENAGERIE[i].
SAYTAP_TO_MENAGERIE: tuple[int, ...] = tuple(SAYTAP_FOOT_ORDER.index(f) for f in MENAGERIE_FOOT_ORDER)
MENAGERIE_TO_SAYTAP: tuple[int, ...] = tuple(MENAGERIE_FOOT_ORDER.index(f) for f in SAYTAP_FOOT_ORDER)


def saytap_to_menagerie(rows: np.ndarray) -> np.ndarray:
    """Reorder the leading foot axis from FL, FR, RL, RR to FR, FL, RR, RL."""
    rows = np.asarray(rows)
    assert rows.shape[0] == 4, f"expected 4 feet on axis 0, got shape {rows.shape}"
    return rows[list(SAYTAP_TO_MENAGERIE)]


def menagerie_to_saytap(rows: np.ndarray) -> np.ndarray:
    """Reorder the leading foot axis from FR, FL, RR, RL to FL, FR, RL, RR."""
    rows = np.asarray(rows)
    assert rows.shape[0] == 4, f"expected 4 feet on axis 0, got shape {rows.shape}"
    return rows[list(MENAGERIE_TO_SAYTAP)]


def foot_dict(values: Sequence[float], order: Sequence[str] = SAYTAP_FOOT_ORDER) -> dict[str, float]:
    """Label four per-foot values with their foot names (in SayTap order by default)."""
    assert len(values) == 4 and len(order) == 4
    return {f: float(v) for f, v in zip(order, values)}
