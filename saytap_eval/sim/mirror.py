"""Left-right mirror maps for the double-pass policy (paper Sec. 3.2).

Everything in the policy's observation and action is in Menagerie order (FR, FL, RR, RL); the
mirror swaps FR<->FL and RR<->RL, flips hip abduction angles, and flips lateral signs: angular
velocity x and z, gravity y, commanded lateral velocity and yaw rate. The contact window's feet
swap the same way at every step, whatever its length (``obs.ObsOptions.look_ahead``); the phase
features (``phase_input``) are left as they are: a mirrored template keeps its timing, only its
legs trade places. History frames (``obs_history``) mirror as the values they repeat.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER
from saytap_eval.sim.a1 import ACT_DIM, OBS_DIM  # noqa: F401  (ACT_DIM re-exported for policy.py)
from saytap_eval.sim.obs import BASE_DIM, PAPER, PROPRIO, ObsOptions

_SWAP_FEET = [MENAGERIE_FOOT_ORDER.index(f) for f in ("FL", "FR", "RL", "RR")]  # new slot i holds mirrored foot
assert [MENAGERIE_FOOT_ORDER[i] for i in _SWAP_FEET] == ["FL", "FR", "RL", "RR"]


def _joint_perm_and_sign() -> tuple[np.ndarray, np.ndarray]:
    perm = np.array([3 * f + j for f in _SWAP_FEET for j in range(3)])
    sign = np.tile([-1.0, 1.0, 1.0], 4)
    return perm, sign


JOINT_PERM, JOINT_SIGN = _joint_perm_and_sign()


@cache
def obs_perm_and_sign(opts: ObsOptions = PAPER) -> tuple[np.ndarray, np.ndarray]:
    """The mirror of an observation with these options: ``mirrored = obs[..., perm] * sign``."""
    perm, sign = [], []
    perm += [0, 1, 2]; sign += [-1, 1, -1]            # angular velocity
    perm += [3, 4, 5]; sign += [1, -1, 1]             # gravity
    perm += [6, 7, 8]; sign += [1, -1, -1]            # command vx, vy, yaw
    for base in (9, 21, 33):                          # joint pos, joint vel, last action
        perm += list(base + JOINT_PERM); sign += list(JOINT_SIGN)
    for k in range(opts.look_ahead):                  # desired contacts: L steps x 4 feet, step-major
        perm += [BASE_DIM + 4 * k + f for f in _SWAP_FEET]; sign += [1] * 4
    if opts.phase_input:                              # cycle position: the same in the mirror
        p = BASE_DIM + 4 * opts.look_ahead
        perm += [p, p + 1]; sign += [1, 1]
    if opts.obs_history:                              # past proprioception: each frame as the base values
        start, width = opts.dim - len(PROPRIO) * opts.obs_history, len(PROPRIO)
        at = {j: i for i, j in enumerate(PROPRIO)}   # base index -> position within a frame
        for k in range(opts.obs_history):
            perm += [start + k * width + at[perm[j]] for j in PROPRIO]; sign += [sign[j] for j in PROPRIO]
    perm, sign = np.array(perm), np.array(sign, dtype=float)
    assert len(perm) == opts.dim and sorted(perm) == list(range(opts.dim))
    perm.setflags(write=False)  # cached and shared: nobody may edit them in place
    sign.setflags(write=False)
    return perm, sign


OBS_PERM, OBS_SIGN = obs_perm_and_sign()
assert len(OBS_PERM) == OBS_DIM


def mirror_obs(obs: np.ndarray, opts: ObsOptions | None = None) -> np.ndarray:
    """Mirror observations; their options are read from the width unless given."""
    perm, sign = obs_perm_and_sign(opts or ObsOptions.from_width(np.shape(obs)[-1]))
    return obs[..., perm] * sign


def mirror_act(act: np.ndarray) -> np.ndarray:
    return act[..., JOINT_PERM] * JOINT_SIGN
