"""The raw arrays of a closed-loop rollout, filled step by step (shared by ``sim.rollout`` and the MPC's rollout).

Conventions (what ``sim.rollout.measure`` expects):

* ``desired`` and ``realized`` are uint8 (N, 4, H) in SayTap foot order (FL, FR, RL, RR); contacts
  handed to :meth:`RawRecorder.after_step` are in the simulator's (Menagerie) order and are
  reordered here. ``desired`` is each template's cyclic pattern over the horizon
  (``metrics.desired_series``); ``realized`` stays 0 where a robot was not measured.
* The pose (``pos`` (N, H, 3), ``yaw`` (N, H), ``tilt`` (N, H) in degrees) is read at the START of a step (:meth:`pose`, before
  the step), so a robot's last pose is never the pose the environment resets a fallen robot to;
  ``vx`` (N, H) is the base-frame forward velocity after the step. Unmeasured cells are NaN.
* ``steps`` (N,) counts the measured steps, up to and including a fall; ``status`` (N,) is "ok",
  "fell" or "unstable" (a non-finite or exploding state; it counts as a fall too).
* A fallen robot is not recorded again: callers record only ``live()`` robots, and a robot leaves
  ``live()`` after the step it fell in.

``as_dict()`` returns {"desired", "realized", "vx", "pos", "yaw", "tilt", "steps", "status",
"horizon"}, the raw dict both rollouts return.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import MENAGERIE_TO_SAYTAP
from saytap_eval.sim import metrics as M

TO_SAYTAP = list(MENAGERIE_TO_SAYTAP)


class RawRecorder:
    """Raw result arrays of ``len(templates)`` robots over ``horizon`` control steps (see the module docstring)."""

    def __init__(self, templates, horizon: int):
        n, H = len(templates), int(horizon)
        self.horizon = H
        self.alive = np.ones(n, dtype=bool)
        self.status = np.array(["ok"] * n, dtype=object)
        self.vx = np.full((n, H), np.nan)
        self.pos = np.full((n, H, 3), np.nan)
        self.yaw = np.full((n, H), np.nan)
        self.tilt = np.full((n, H), np.nan)
        self.desired = (np.stack([M.desired_series(t.pattern, H) for t in templates]).astype(np.uint8) if n
                        else np.zeros((0, 4, H), np.uint8))
        self.realized = np.zeros((n, 4, H), dtype=np.uint8)
        self.steps = np.zeros(n, dtype=int)

    def live(self) -> np.ndarray:
        """Indices of the robots still measured (a new array: it does not change as robots fall)."""
        return np.flatnonzero(self.alive)

    def any_alive(self) -> bool:
        return bool(self.alive.any())

    def pose(self, k: int, robots, qpos) -> None:
        """Record the pose at the start of step ``k``.

        Args:
            robots: a robot index or an index array.
            qpos: the robots' qpos rows (..., nq): position 0:3, quaternion (w, x, y, z) 3:7.
        """
        qpos = np.asarray(qpos)
        self.pos[robots, k] = qpos[..., 0:3]
        self.yaw[robots, k] = M.yaw_from_quat(qpos[..., 3:7])
        self.tilt[robots, k] = M.tilt_from_quat(qpos[..., 3:7])

    def after_step(self, k: int, robots, vx, contact, fell, unstable) -> None:
        """Record step ``k``'s outcome for ``robots`` (an index or index array; the values are theirs alone).

        Args:
            vx: base-frame forward velocity after the step.
            contact: (..., 4) foot contacts in the simulator's (Menagerie) order.
            fell: fell in this step (an unstable robot counts as fallen); it is not recorded again.
            unstable: the state became non-finite or exploded (status "unstable" rather than "fell").
        """
        robots = np.atleast_1d(robots)
        fell, unstable = np.atleast_1d(fell).astype(bool), np.atleast_1d(unstable).astype(bool)
        self.vx[robots, k] = vx
        self.realized[robots, :, k] = np.asarray(contact)[..., TO_SAYTAP]
        self.steps[robots] = k + 1
        self.status[robots[unstable]] = "unstable"
        self.status[robots[fell & ~unstable]] = "fell"
        self.alive[robots[fell]] = False

    def as_dict(self) -> dict:
        return {"desired": self.desired, "realized": self.realized, "vx": self.vx, "pos": self.pos, "yaw": self.yaw,
                "tilt": self.tilt, "steps": self.steps, "status": self.status, "horizon": self.horizon}
