"""The 8 reward terms of the paper's App. B, as pure functions of batched arrays.

Weights live in ``config.RewardScales`` (as printed, except w2: see there). As in legged_gym, each
weighted term is multiplied by the control period dt = 0.02 s. ``foot_clearance`` is an optional
ninth term (not the paper's; issue 9 ablations), computed only when its weight is not 0;
``termination`` (legged_gym's, not the paper's either) and ``low_height`` (issue 20's fine-tunes) are
added after the clip.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.sim.a1 import HIP_JOINTS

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


def foot_clearance(foot_height: np.ndarray, desired: np.ndarray, target: float) -> np.ndarray:
    """Swing-foot clearance, in [0, 1]: the mean over the 4 feet of swing * min(height / target, 1).

    A foot the template wants up (desired contact 0) earns in proportion to its sole's height above
    the floor, fully from ``target`` up; stance feet earn nothing. walk-these-ways' analogue
    (``_reward_feet_clearance_cmd_linear``) penalises the squared error to a swing-phase height
    profile; we have no per-foot swing clock for arbitrary templates, so this saturating form pays
    for lifting without paying for lifting higher than ``target``, and, like r3, is a mean over feet.

    Args:
        foot_height: (N, 4) sole heights above the floor (m), the same foot order as ``desired``.
        desired: (N, 4) desired contact flags (1 = on the ground).
        target: the height (m) that earns the full reward.
    """
    swing = 1.0 - desired.astype(float)
    return (swing * np.clip(foot_height / target, 0.0, 1.0)).mean(axis=1)


def total(t: dict[str, np.ndarray], dt: float, weights: dict[str, float], only_positive: bool) -> np.ndarray:
    """Weighted sum of the terms times dt, clipped at 0 when ``only_positive`` (legged_gym).

    A term whose weight is 0 is switched off and need not be in ``t`` (the optional ``foot_clearance``);
    ``weights`` holds the per-step terms only: ``termination`` goes to ``with_termination``.
    """
    r = sum(w * t[k] for k, w in weights.items() if w != 0) * dt
    return np.maximum(r, 0.0) if only_positive else r


def with_termination(r: np.ndarray, fell: np.ndarray, dt: float, weight: float) -> np.ndarray:
    """``r`` plus ``weight`` x dt on the robots that fell this step (legged_gym's termination term).

    Added after ``total``'s only-positive clip, as legged_gym's ``compute_reward`` does, so that a
    negative weight is a penalty the clip cannot cancel; timeouts are not falls and cost nothing.
    """
    return with_penalty(r, fell.astype(float), dt, weight)


def low_height(height: np.ndarray, floor: float, fall: float) -> np.ndarray:
    """The trunk's shortfall below ``floor`` as a share of the margin down to ``fall``, in [0, 1].

    0 at or above ``floor``, 1 at or below the fall height; linear between, so that a landing that
    sinks toward the fall is penalised in proportion before it becomes one. Weighted by
    ``RewardScales.low_height`` and added after the only-positive clip (``with_penalty``).

    Args:
        height: (N,) trunk heights (m).
        floor: the height the penalty starts at (``SimConfig.height_floor``).
        fall: the fall height (``SimConfig.min_height``), below ``floor``.
    """
    return np.clip((floor - np.asarray(height, dtype=float)) / (floor - fall), 0.0, 1.0)


def with_penalty(r: np.ndarray, term: np.ndarray, dt: float, weight: float) -> np.ndarray:
    """``r`` plus ``weight`` x dt x ``term``, after the clip (the falls' and ``low_height``'s); ``r`` itself at weight 0."""
    return r + weight * dt * term if weight else r
