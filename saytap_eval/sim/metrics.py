"""Closed-loop metrics as pure functions of batched arrays (paper Sec. 4.2, Fig. 6; issue 8).

Shapes: N robots, 4 feet (any fixed order), H control steps of the requested horizon. ``valid``
(N, H) is True for the steps measured before a robot's first fall. Every contact metric is taken
over the WHOLE horizon: a cell after a fall is scored as the opposite of what was wanted, so a
rollout that falls at 1 s of 10 s cannot score an agreement above 0.1 and cannot hide its fall
behind the good steps before it. Undefined values are NaN (callers turn them into ``None``).

The chance level is the agreement of a controller that keeps all four feet on the ground, on the
same desired pattern: the share of desired-1 cells. A stand scores 1.0 with that controller and a
trot about 0.57, so agreement alone must always be read against it (or as Cohen's kappa).
``best_constant_agreement`` is the stronger chance level (issue 21): the best controller that holds
each foot in one state, the foot's more frequent desired state (a foot mostly in the air is held up).
"""

from __future__ import annotations

import numpy as np


def valid_mask(steps: np.ndarray, horizon: int) -> np.ndarray:
    """(N, H) mask of the first ``steps[i]`` steps of each robot."""
    return np.arange(horizon)[None, :] < np.asarray(steps)[:, None]


def desired_series(pattern: np.ndarray, horizon: int) -> np.ndarray:
    """(4, H) desired contacts of a cyclic template over the horizon.

    The environment advances the phase before it reads the pattern, so control step k (0-based)
    wants column (k + 1) mod T (see ``A1Env.step``).
    """
    pattern = np.asarray(pattern)
    return pattern[:, (np.arange(horizon) + 1) % pattern.shape[1]]


def scored_realized(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Realized contacts with every cell after a fall replaced by the opposite of the desired one."""
    d = np.asarray(desired).astype(bool)
    r = np.asarray(realized).astype(bool)
    return np.where(np.asarray(valid)[:, None, :], r, ~d)


def contact_agreement(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray, per_foot: bool = False) -> np.ndarray:
    """Share of (foot, step) cells of the whole horizon where realized equals desired: (N,) or (N, 4)."""
    hit = scored_realized(desired, realized, valid) == np.asarray(desired).astype(bool)
    return hit.mean(axis=2) if per_foot else hit.mean(axis=(1, 2))


def chance_agreement(desired: np.ndarray) -> np.ndarray:
    """(N,) agreement of an all-feet-down controller on the same pattern (the share of desired 1s)."""
    return np.asarray(desired).astype(bool).mean(axis=(1, 2))


def best_constant_agreement(desired: np.ndarray) -> np.ndarray:
    """(N,) agreement of the best constant-per-foot controller on the same pattern.

    Each foot is held in its more frequent desired state over the horizon, so the foot scores
    max(share of desired 1s, share of desired 0s); the result is the mean over the feet. It is at
    least ``chance_agreement`` (all feet held down) and equals it when every foot is down at least
    half of the time.
    """
    ones = np.asarray(desired).astype(bool).mean(axis=2)  # (N, feet)
    return np.maximum(ones, 1.0 - ones).mean(axis=1)


def contact_kappa(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(N,) Cohen's kappa between desired and realized contact over all feet and steps.

    kappa = (p_o - p_e) / (1 - p_e), with p_o the agreement and p_e the agreement expected from the
    two marginals alone. NaN where the desired pattern is constant (a stand): there is no timing to
    agree on and kappa is 0 or undefined whatever the controller does.
    """
    d = np.asarray(desired).astype(bool)
    r = scored_realized(d, realized, valid)
    p_o = (d == r).mean(axis=(1, 2))
    pd1, pr1 = d.mean(axis=(1, 2)), r.mean(axis=(1, 2))
    p_e = pd1 * pr1 + (1 - pd1) * (1 - pr1)
    constant = (pd1 == 0) | (pd1 == 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = (p_o - p_e) / (1 - p_e)
    return np.where(constant, np.nan, k)


def _recall(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray, want: bool, per_foot: bool) -> np.ndarray:
    d = np.asarray(desired).astype(bool) == want
    r = scored_realized(desired, realized, valid) == want
    axes = 2 if per_foot else (1, 2)
    n = d.sum(axis=axes)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(n > 0, (d & r).sum(axis=axes) / np.maximum(n, 1), np.nan)


def stance_recall(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray, per_foot: bool = False) -> np.ndarray:
    """Share of desired-1 (stance) cells realized as 1; NaN where none is wanted. (N,) or (N, 4)."""
    return _recall(desired, realized, valid, True, per_foot)


def swing_recall(desired: np.ndarray, realized: np.ndarray, valid: np.ndarray, per_foot: bool = False) -> np.ndarray:
    """Share of desired-0 (swing) cells realized as 0; NaN where none is wanted. (N,) or (N, 4).

    An all-feet-down controller scores 1 on stance recall and 0 here.
    """
    return _recall(desired, realized, valid, False, per_foot)


def fall_time_s(steps: np.ndarray, fell: np.ndarray, dt: float) -> np.ndarray:
    """(N,) time of the first fall (the end of the last measured step), NaN where the robot did not fall."""
    return np.where(np.asarray(fell, dtype=bool), np.asarray(steps) * dt, np.nan)


def yaw_from_quat(q: np.ndarray) -> np.ndarray:
    """Yaw (rad) of unit quaternions (..., 4) in MuJoCo's w, x, y, z order."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def tilt_from_quat(q: np.ndarray) -> np.ndarray:
    """Tilt (degrees) of unit quaternions (..., 4), w, x, y, z: the angle between the body's up axis
    and the world's (cos = 1 - 2 (x^2 + y^2)); 0 upright, 90 on its side."""
    _, x, y, _ = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.degrees(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


def _last_valid(valid: np.ndarray) -> np.ndarray:
    return np.asarray(valid).sum(axis=1) - 1


def heading_drift_deg(yaw: np.ndarray, valid: np.ndarray, settle: int) -> np.ndarray:
    """(N,) signed yaw change (degrees, counter-clockwise positive) from step ``settle`` to the last measured step.

    Yaw is unwrapped first, so a robot that turns more than half a circle is not folded back.
    The first ``settle`` steps are left out, as for the mean velocity: the start from rest wobbles.
    NaN where fewer than ``settle + 1`` steps were measured.
    """
    yaw = np.unwrap(np.nan_to_num(np.asarray(yaw, dtype=float)), axis=1)
    if yaw.shape[1] <= settle:
        return np.full(len(yaw), np.nan)
    last = _last_valid(valid)
    out = np.degrees(yaw[np.arange(len(yaw)), np.maximum(last, settle)] - yaw[:, settle])
    return np.where(last >= settle, out, np.nan)


def lateral_drift_m(pos: np.ndarray, yaw: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(N,) signed sideways displacement (m, left positive) from the first to the last measured step,
    in the frame of the robot's heading at the first step.

    Args:
        pos: (N, H, 2) or (N, H, 3) base position in the world; only x and y are used.
        yaw: (N, H) base yaw (rad).
        valid: (N, H) measured steps.
    """
    pos = np.asarray(pos, dtype=float)
    last = _last_valid(valid)
    rows = np.arange(len(pos))
    if pos.shape[1] == 0:
        return np.full(len(pos), np.nan)
    delta = pos[rows, np.maximum(last, 0), :2] - pos[:, 0, :2]
    yaw0 = np.asarray(yaw, dtype=float)[:, 0]
    side = -np.sin(yaw0) * delta[:, 0] + np.cos(yaw0) * delta[:, 1]  # the start frame's y (left) axis
    return np.where(last >= 0, side, np.nan)


def mean_vx(vx: np.ndarray, valid: np.ndarray, settle: int) -> np.ndarray:
    """(N,) mean forward velocity (base frame) over the measured steps after ``settle``; NaN if none."""
    vx = np.asarray(vx, dtype=float)
    m = np.asarray(valid, dtype=bool).copy()
    m[:, :settle] = False
    m &= np.isfinite(vx)
    n = m.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, np.where(m, vx, 0.0).sum(axis=1) / np.maximum(n, 1), np.nan)


def vx_error(mean: np.ndarray, command: np.ndarray) -> np.ndarray:
    """(N,) |mean vx - commanded vx|; NaN where the mean is undefined."""
    return np.abs(np.asarray(mean, dtype=float) - np.asarray(command, dtype=float))
