"""The 8 reward terms of the paper's App. B, as pure functions of batched arrays.

Weights live in ``config.RewardScales`` (as printed, except w2: see there). As in legged_gym, each
weighted term is multiplied by the control period dt = 0.02 s.
"""

from __future__ import annotations

import numpy as np

from .a1 import HIP_JOINTS

HIP = HIP_JOINTS  # hip-abduction joints in the 12-vector (Menagerie order, 3 per leg)


def terms(v_base: np.ndarray, w_base: np.ndarray, cmd_vx: np.ndarray, contact: np.ndarray, desired: np.ndarray,
          action: np.ndarray, last_action: np.ndarray, collisions: np.ndarray, is_bound: np.ndarray) -> dict[str, np.ndarray]:
    """Unweighted r1..r8 for N robots.

    Args:
        v_base, w_base: (N, 3) linear and angular velocity in the base frame.
        cmd_vx: (N,) commanded forward velocity.
        contact, desired: (N, 4) realized and desired contact flags (same foot order).
        action, last_action: (N, 12).
        collisions: (N,) number of thighs and calves touching something with force > 0.1 N.
        is_bound: (N,) bool; r5 and r6 do not apply to BOUND (nor, in the wide distribution, to PRONK).
    """
    stable = (~is_bound).astype(float)
    return {
        "lin_vel": np.exp(-4.0 * ((v_base[:, 0] - cmd_vx) ** 2 + v_base[:, 1] ** 2)),
        "yaw_rate": np.exp(-4.0 * w_base[:, 2] ** 2),
        "contact": np.abs(contact.astype(float) - desired.astype(float)).mean(axis=1),
        "action_rate": ((action - last_action) ** 2).sum(axis=1),
        "roll_pitch_rate": stable * (w_base[:, 0] ** 2 + w_base[:, 1] ** 2),
        "vertical_vel": stable * v_base[:, 2] ** 2,
        "collision": collisions.astype(float),
        "hip": np.abs(action[:, HIP]).sum(axis=1),
    }


def total(t: dict[str, np.ndarray], dt: float, weights: dict[str, float], only_positive: bool) -> np.ndarray:
    """Weighted sum of the terms times dt, clipped at 0 when ``only_positive`` (legged_gym)."""
    r = sum(w * t[k] for k, w in weights.items()) * dt
    return np.maximum(r, 0.0) if only_positive else r
