"""Swing legs: Raibert footholds, the swing curve, and the per-leg torque laws.

Foothold (world xy, Raibert 1986 / Cheetah-Software's ConvexMPCLocomotion):
    p_f = hip(t_td) + v T_stance / 2 + k (v - v_cmd) + (h / g)^(1/2) / 2 * (v x omega_z)   (optional term)
with hip(t_td) the hip (thigh origin) projected along the commanded velocity to the touchdown time.
The swing curve (``foot_curve``) runs over the leg's own swing duration in the schedule: xy by a
smoothstep (cubic Bezier with zero end velocities), z up to an apex and down again, each half a
cubic Bezier, the descent ending a little below the ground with a downward velocity so that a
tracking lag still touches down at the scheduled stance step.

Leg torques (``swing_torque``): task-space acceleration a = a_ff + Kp (p_d - p) + Kd (v_d - v),
mapped to joint space through the leg's 3 x 3 Jacobian (damped inverse) and the leg's block of
the mass matrix, plus MuJoCo's bias forces (gravity, Coriolis) of the leg's joints.
Stance torques (``stance_torque``): tau = -J_leg^T f, f the world-frame ground force on the robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SwingParams:
    """Swing parameters.

    Attributes:
        apex: swing height (m) for swings of ``apex_time`` s or longer; shorter swings scale down.
        apex_time: swing duration at which the full apex is used.
        min_apex: smallest apex (m).
        land_depth: after the schedule's touchdown the reference keeps descending to this far below
            the standing foot-site height (m).
        contact_z: foot-site height at which the foot sphere touches the floor (its radius).
        td_margin, td_speed: the descent reaches contact_z + td_margin at the END of the swing
            window, moving down at td_speed, so touchdown falls in the first stance step (not the
            last swing step, which would be an early, mismatched contact).
        k_raibert, k_raibert_y: velocity-error gains of the foothold, forward and sideways (s).
        centripetal: weight of the height-dependent centripetal term (0 disables it).
        max_step: clamp of the foothold relative to the projected hip (m, x and y).
        kp, kd: task-space PD gains (1/s^2, 1/s), applied as accelerations.
        raised: foot position (body frame, relative to the hip) of a leg up the whole cycle.
        foot_z: foot-site height (world) of a standing foot.
    """

    apex: float = 0.08
    apex_time: float = 0.2
    min_apex: float = 0.04
    land_depth: float = 0.015
    contact_z: float = 0.02
    td_margin: float = 0.004
    td_speed: float = 0.4
    k_raibert: float = 0.1
    k_raibert_y: float = 0.05
    centripetal: float = 0.0
    max_step: float = 0.18
    kp: float = 1600.0
    kd: float = 70.0
    raised: tuple = (0.0, 0.0, -0.16)
    foot_z: float = 0.018


def foothold(hip_td: np.ndarray, v: np.ndarray, v_cmd: np.ndarray, t_stance: float, omega_z: float,
             height: float, p: SwingParams) -> np.ndarray:
    """(2,) world xy foothold for one leg.

    Args:
        hip_td: (2,) hip xy projected to the touchdown time.
        v, v_cmd: (2,) actual and commanded horizontal velocity (world).
        t_stance: the leg's stance duration (s).
        omega_z: yaw rate (rad/s).
        height: com height (m).
    """
    rel = v * t_stance / 2 + np.array([p.k_raibert, p.k_raibert_y]) * (v - v_cmd)
    if p.centripetal:
        rel = rel + p.centripetal * np.sqrt(height / 9.81) * np.array([v[1] * omega_z, -v[0] * omega_z])
    return hip_td + np.clip(rel, -p.max_step, p.max_step)


def _bezier(s: float, a: float, b: float, va: float, vb: float, dur: float):
    """Cubic Hermite from a (velocity va) to b (velocity vb) over ``dur`` s, at phase s in [0, 1]: (x, xdot, xddot)."""
    s = min(max(s, 0.0), 1.0)
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    e00, e10, e01, e11 = 12 * s - 6, 6 * s - 4, -12 * s + 6, 6 * s - 2
    x = h00 * a + h10 * dur * va + h01 * b + h11 * dur * vb
    xd = (d00 * a + d10 * dur * va + d01 * b + d11 * dur * vb) / dur
    xdd = (e00 * a + e10 * dur * va + e01 * b + e11 * dur * vb) / dur**2
    return x, xd, xdd


def foot_curve(t: float, duration: float, p0: np.ndarray, pf: np.ndarray, p: SwingParams):
    """Swing reference at time t since liftoff: (pos (3,), vel (3,), acc (3,)) in the world frame.

    Args:
        t: time since the swing began (s).
        duration: the leg's swing duration (s).
        p0: (3,) liftoff foot position; pf: (2,) foothold xy.
    """
    s = t / duration
    pos, vel, acc = np.zeros(3), np.zeros(3), np.zeros(3)
    for a in range(2):
        pos[a], vel[a], acc[a] = _bezier(s, p0[a], pf[a], 0.0, 0.0, duration)
    apex = np.clip(p.apex * duration / p.apex_time, p.min_apex, p.apex)
    top = max(p0[2], p.foot_z) + apex
    td = p.contact_z + p.td_margin
    half = duration / 2
    if s < 0.5:
        pos[2], vel[2], acc[2] = _bezier(s * 2, p0[2], top, 0.0, 0.0, half)
    elif s < 1.0:
        pos[2], vel[2], acc[2] = _bezier(s * 2 - 1, top, td, 0.0, -p.td_speed, half)
    else:  # past the planned touchdown: keep descending
        pos[2] = max(td - p.td_speed * (t - duration), p.foot_z - p.land_depth)
        vel[2], acc[2] = -p.td_speed, 0.0
    return pos, vel, acc


def swing_torque(J: np.ndarray, M: np.ndarray, bias: np.ndarray, p: np.ndarray, v: np.ndarray,
                 p_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray, sp: SwingParams) -> np.ndarray:
    """(3,) joint torques tracking a foot reference.

    Args:
        J: (3, 3) foot-site Jacobian w.r.t. the leg's joints (world frame).
        M: (3, 3) the leg's block of the joint-space mass matrix; bias: (3,) its bias forces.
        p, v: foot position and velocity (world); p_d, v_d, a_d: reference.
    """
    a = a_d + sp.kp * (p_d - p) + sp.kd * (v_d - v)
    lam = 1e-4
    qdd = J.T @ np.linalg.solve(J @ J.T + lam * np.eye(3), a)
    return M @ qdd + bias


def stance_torque(J: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(3,) joint torques making the foot push the ground so that it pushes the robot with f (world)."""
    return -J.T @ f
