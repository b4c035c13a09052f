"""Single-rigid-body (SRB) model and the condensed convex-MPC QP (Di Carlo et al., IROS 2018).

State (13): x = [roll, pitch, yaw, p (3), omega (3), v (3), g], world frame, p the centre of mass,
omega the world-frame angular velocity and g = -9.81 a constant state that carries gravity.
Inputs: the ground reaction force on the robot at each stance foot (world frame, 3 per foot).
Linearized about the current yaw (Theta_dot ~ Rz(yaw)^T omega) and the current world inertia;
the torque arm r_i = foot_i - com is time-varying along the horizon (planned footholds, planned
com), so each horizon step has its own B_j. A_c is nilpotent (A_c^3 = 0), so the zero-order-hold
discretization is exact in closed form: A_d = I + A dt + A^2 dt^2 / 2, B_d = (I dt + A dt^2 / 2) B_c.

Condensing: X = Aqp x0 + Bqp U, with U holding only the STANCE legs' forces of each horizon step
(swing legs' variables are removed, not constrained to zero), so the QP has 3 x (stance feet
summed over the horizon) variables: 72 for a trot at N = 12, 144 for a stand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NX = 13
GRAVITY = 9.81


def skew(r: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrices, skew(a) @ b = a x b."""
    r = np.asarray(r, dtype=float)
    out = np.zeros(r.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -r[..., 2], r[..., 1], -r[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = r[..., 2], -r[..., 1], r[..., 0]
    return out


def euler_zyx(R: np.ndarray) -> np.ndarray:
    """Rotation matrix (body to world) -> (roll, pitch, yaw), Z-Y-X convention."""
    pitch = -np.arcsin(np.clip(R[2, 0], -1.0, 1.0))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass
class SRBParams:
    """Model, cost and constraint parameters of the MPC.

    Attributes:
        mass: kg (the nominal A1's total, legs included: the SRB lumps the legs into the body).
        inertia: (3, 3) body-frame inertia about the com.
        dt: MPC step (s), one template column.
        horizon: N, number of steps previewed.
        q: (13,) diagonal state weights (roll, pitch, yaw, p, omega, v, g).
        alpha: weight of the forces' deviation from the weight shared equally by the stance feet.
        mu: friction coefficient of the pyramid |f_x| + |f_y| <= mu f_z (None: the controller sets a
            margin times the model's friction; see NOTES.md).
        f_min, f_max: normal force bounds of a stance foot (N).
    """

    mass: float = 12.453
    inertia: np.ndarray = None
    dt: float = 0.02
    horizon: int = 16
    q: np.ndarray = None
    alpha: float = 2e-5
    mu: float | None = None
    f_min: float = 10.0
    f_max: float = 160.0

    def __post_init__(self):
        if self.inertia is None:
            self.inertia = np.diag([0.10, 0.26, 0.28])
        if self.q is None:
            self.q = np.array([5.0, 5.0, 5.0, 30.0, 5.0, 100.0, 0.2, 0.2, 0.3, 2.0, 2.0, 1.0, 0.0])


def continuous(yaw: float, inertia_world_inv: np.ndarray, r: np.ndarray, mass: float):
    """(A_c (13, 13), B_c (13, 3 * len(r))) for feet at arms r (n, 3)."""
    A = np.zeros((NX, NX))
    A[0:3, 6:9] = rot_z(yaw).T
    A[3:6, 9:12] = np.eye(3)
    A[11, 12] = 1.0
    k = len(r)
    B = np.zeros((NX, k, 3))  # all feet at once: this is the QP build's hot path
    B[6:9] = np.einsum("ab,kbc->akc", inertia_world_inv, skew(np.reshape(r, (k, 3))))
    B[9:12] = (np.eye(3) / mass)[:, None, :]
    return A, B.reshape(NX, 3 * k)


def build_qp(x0: np.ndarray, x_ref: np.ndarray, R: np.ndarray, arms: np.ndarray, contacts: np.ndarray,
             p: SRBParams):
    """The condensed QP of one MPC solve, swing legs' variables removed.

    Args:
        x0: (13,) current state.
        x_ref: (N, 13) reference states of horizon steps 1..N.
        R: (3, 3) current body-to-world rotation (world inertia I_w = R I R^T).
        arms: (N, 4, 3) foot minus com, world frame, per horizon step and leg (Menagerie order).
        contacts: (N, 4) bool: legs in stance at each horizon step.
        p: parameters.

    Returns:
        dict with H (n, n), g (n,), C (4 n/3, n), l, u (pyramid rows), lb, ub (box), and
        ``index`` (n/3, 2) int: the (horizon step, leg) of each force triple.
    """
    N = len(x_ref)
    iw_inv = np.linalg.inv(R @ p.inertia @ R.T)
    index = np.argwhere(contacts[:N]).astype(int).reshape(-1, 2)  # (step, leg), step-major: u's order
    k = len(index)
    n = 3 * k
    # every stance foot's B_c columns in one call; X_m depends on u_j through A_d^(m-j) B_j, m >= j
    A, Bc = continuous(x0[2], iw_inv, arms[index[:, 0], index[:, 1]].reshape(k, 3), p.mass)
    dt = p.dt
    Ad = np.eye(NX) + A * dt + A @ A * (dt * dt / 2)
    Bmap = np.eye(NX) * dt + A * (dt * dt / 2)
    powers = np.empty((N + 1, NX, NX))
    powers[0] = np.eye(NX)
    for m in range(1, N + 1):
        powers[m] = Ad @ powers[m - 1]
    PB = powers[:N] @ (Bmap @ Bc)  # (N, 13, n): lag L -> A_d^L B
    lag = np.arange(N)[:, None] - np.repeat(index[:, 0], 3)[None, :]  # (N, n): row step minus u's step
    Bqp = PB[np.maximum(lag, 0), :, np.arange(n)[None, :]] * (lag >= 0)[..., None]  # (N, n, 13)
    Bqp = Bqp.transpose(0, 2, 1).reshape(N * NX, n)
    free = (powers[1:] @ x0).reshape(-1)
    qw = np.tile(p.q, N)
    BtQ = Bqp.T * qw
    # force cost alpha/2 |u - u_g|^2 about the weight shared by the stance feet: a cost on |u|
    # itself biases the com down, by more the heavier the robot (payload preset: 4.5 cm, a fall)
    n_st = np.bincount(index[:, 0], minlength=N) if len(index) else np.zeros(N)
    u_g = np.zeros(n)
    if len(index):
        u_g[2::3] = p.mass * GRAVITY / n_st[index[:, 0]]
    H = BtQ @ Bqp + p.alpha * np.eye(n)
    g = BtQ @ (free - x_ref.reshape(-1)) - p.alpha * u_g
    H = 0.5 * (H + H.T)
    # Friction pyramid rows per force triple: +-f_x +-f_y - mu f_z <= 0. This is MuJoCo's own
    # pyramidal cone (condim 3: edges n +- mu t1, n +- mu t2, so |f_t1| + |f_t2| <= mu f_n), not the
    # box |f_x|, |f_y| <= mu f_z, which allows up to 2 mu f_z of combined tangential force.
    k = len(index)
    C = np.zeros((4 * k, n))
    rows = np.arange(k)
    for r_i, (sx, sy) in enumerate(((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))):
        C[4 * rows + r_i, 3 * rows] = sx
        C[4 * rows + r_i, 3 * rows + 1] = sy
        C[4 * rows + r_i, 3 * rows + 2] = -p.mu
    lb = np.tile([-p.mu * p.f_max, -p.mu * p.f_max, p.f_min], k)
    ub = np.tile([p.mu * p.f_max, p.mu * p.f_max, p.f_max], k)
    return {"H": H, "g": g, "C": C, "l": np.full(4 * k, -1e20), "u": np.zeros(4 * k), "lb": lb, "ub": ub,
            "index": index}


def forces_by_leg(x: np.ndarray, index: np.ndarray, step: int = 0) -> np.ndarray:
    """(4, 3) forces of horizon step ``step`` from a QP solution (zeros for legs without variables)."""
    f = np.zeros((4, 3))
    for t, (j, i) in enumerate(index):
        if j == step:
            f[i] = x[3 * t:3 * t + 3]
    return f
