"""Left-right mirror maps for the double-pass policy (paper Sec. 3.2).

Everything in the policy's observation and action is in Menagerie order (FR, FL, RR, RL); the
mirror swaps FR<->FL and RR<->RL, flips hip abduction angles, and flips lateral signs: angular
velocity x and z, gravity y, commanded lateral velocity and yaw rate.
"""

from __future__ import annotations

import numpy as np

from ..constants import MENAGERIE_FOOT_ORDER
from .a1 import ACT_DIM, OBS_DIM  # noqa: F401  (ACT_DIM re-exported for policy.py)

_SWAP_FEET = [MENAGERIE_FOOT_ORDER.index(f) for f in ("FL", "FR", "RL", "RR")]  # new slot i holds mirrored foot
assert [MENAGERIE_FOOT_ORDER[i] for i in _SWAP_FEET] == ["FL", "FR", "RL", "RR"]


def _joint_perm_and_sign() -> tuple[np.ndarray, np.ndarray]:
    perm = np.array([3 * f + j for f in _SWAP_FEET for j in range(3)])
    sign = np.tile([-1.0, 1.0, 1.0], 4)
    return perm, sign


JOINT_PERM, JOINT_SIGN = _joint_perm_and_sign()


def _obs_perm_and_sign() -> tuple[np.ndarray, np.ndarray]:
    perm, sign = [], []
    perm += [0, 1, 2]; sign += [-1, 1, -1]            # angular velocity
    perm += [3, 4, 5]; sign += [1, -1, 1]             # gravity
    perm += [6, 7, 8]; sign += [1, -1, -1]            # command vx, vy, yaw
    for base in (9, 21, 33):                          # joint pos, joint vel, last action
        perm += list(base + JOINT_PERM); sign += list(JOINT_SIGN)
    for k in range(5):                                # desired contacts: 5 steps x 4 feet, step-major
        perm += [45 + 4 * k + f for f in _SWAP_FEET]; sign += [1] * 4
    return np.array(perm), np.array(sign, dtype=float)


OBS_PERM, OBS_SIGN = _obs_perm_and_sign()
assert len(OBS_PERM) == OBS_DIM


def mirror_obs(obs: np.ndarray) -> np.ndarray:
    return obs[..., OBS_PERM] * OBS_SIGN


def mirror_act(act: np.ndarray) -> np.ndarray:
    return act[..., JOINT_PERM] * JOINT_SIGN
