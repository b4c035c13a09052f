"""Foot positions of a batch of A1 states by forward kinematics in numpy (for ``rewards.foot_clearance``).

``mujoco.rollout`` returns states and sensor data, not body poses, and a new foot-height sensor
would change the model file and its ``nsensordata`` layout. The chain trunk -> hip -> thigh -> calf
-> foot site is short, so the foot positions are computed here from the model's own body offsets,
orientations and hinge axes (read at construction, so the Menagerie model works too) and the
state's qpos: the same transforms as MuJoCo's ``mj_kinematics`` (checked against it in the tests).
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER
from saytap_eval.sim.a1 import FOOT_RADIUS


def quat_to_mat(q: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions (w, x, y, z; normalised here, as MuJoCo does for free joints) -> (..., 3, 3)."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
                     np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
                     np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


class FootKinematics:
    """World positions and sole heights of the four foot sites (Menagerie order FR, FL, RR, RL).

    Args:
        model: the MjModel; each ``{leg}_foot_site`` must hang below the free-jointed trunk through
            the same number of bodies with one hinge joint each (true of the toolkit's A1 and of Menagerie's).
    """

    def __init__(self, model):
        import mujoco

        chains, sites = [], []
        for leg in MENAGERIE_FOOT_ORDER:
            site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot_site")
            if site < 0:
                raise ValueError(f"the model has no {leg}_foot_site")
            chain, b = [], int(model.site_bodyid[site])
            while model.body_jntnum[b] == 1 and model.jnt_type[model.body_jntadr[b]] == mujoco.mjtJoint.mjJNT_HINGE:
                j = int(model.body_jntadr[b])
                chain.append((model.body_pos[b], quat_to_mat(model.body_quat[b]), model.jnt_pos[j], model.jnt_axis[j],
                              model.jnt_qposadr[j]))
                b = int(model.body_parentid[b])
            root = model.body_jntadr[b]
            if model.body_jntnum[b] != 1 or model.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE or model.jnt_qposadr[root]:
                raise ValueError(f"{leg}_foot_site does not hang from a free-jointed trunk through hinge joints")
            chains.append(chain[::-1])  # trunk side first
            sites.append(model.site_pos[site])
        if len({len(c) for c in chains}) != 1:
            raise ValueError("the four legs have chains of different lengths")
        # Per level of the chain, the four legs' constants, (4, ...) each. A body's rotation after its hinge
        # is rot @ Rj(q) = rot + sin q rot K + (1 - cos q) rot K^2 (Rodrigues, K the axis' cross matrix), and
        # rotating about the anchor jnt_pos moves the origin by rot @ (jnt_pos - Rj jnt_pos); so each level is
        # one batched 3x3 product and one matrix-vector product.
        self.levels = []
        for level in zip(*chains):
            pos, rot, jpos, axis, adr = (np.array(x, dtype=float) for x in zip(*level))
            k = np.zeros((4, 3, 3))
            k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
            k -= k.transpose(0, 2, 1)
            rk, rk2 = rot @ k, rot @ k @ k
            u, w = np.einsum("kij,kj->ki", rk, jpos), np.einsum("kij,kj->ki", rk2, jpos)
            self.levels.append((pos, rot, rk, rk2, u, w, adr.astype(int)))
        self.site_pos = np.array(sites, dtype=float)

    def positions(self, qpos: np.ndarray) -> np.ndarray:
        """(N, nq) joint positions -> (N, 4, 3) world positions of the foot sites."""
        qpos = np.asarray(qpos, dtype=float)
        p = np.repeat(qpos[:, None, 0:3], 4, axis=1)  # (N, 4, 3): every leg starts at the trunk
        r = np.repeat(quat_to_mat(qpos[:, 3:7])[:, None], 4, axis=1)  # (N, 4, 3, 3)
        for pos, rot, rk, rk2, u, w, adr in self.levels:
            s, c1 = np.sin(qpos[:, adr])[:, :, None], 1.0 - np.cos(qpos[:, adr])[:, :, None]  # (N, 4, 1)
            p = p + np.einsum("nkij,nkj->nki", r, pos - s * u - c1 * w)
            r = r @ (rot + s[..., None] * rk + c1[..., None] * rk2)
        return p + np.einsum("nkij,kj->nki", r, self.site_pos)

    def sole_heights(self, qpos: np.ndarray) -> np.ndarray:
        """(N, 4) height of each foot's sole above the floor plane z = 0 (site centre minus the foot radius)."""
        return self.positions(qpos)[:, :, 2] - FOOT_RADIUS
