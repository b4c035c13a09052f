"""The privileged critic's extra observation (``SimConfig.privileged_critic``; not the paper's, issue 9).

An asymmetric actor-critic, as in walk-these-ways and MuJoCo Playground (``privileged_state``): the
critic exists only in training, so it may see what the robot cannot, and a value that knows the
dynamics a robot runs on is a better baseline for the actor's advantages under dynamics
randomization. Per robot, after the critic's base linear velocity (columns ``obs.PRIVILEGED``):

- ``dyn.*`` (8): its model's ``dynamics.PARAMETERS`` (damping, friction, payload, CoM shift x/y/z,
  motor strength, latency), scaled by ``Randomization.scale`` so each range spans [-1, 1]; a robot
  on a nominal model gets the nominal values.
- ``foot_contact[*]`` (4): the realized contacts the reward uses, Menagerie order (0 or 1).
- ``foot_height[*]`` (4): sole heights above the floor (``kinematics.FootKinematics``) x ``HEIGHT_SCALE``.

Pushes are left out: ``dynamics.Pushes`` gives one-step velocity kicks, not a lasting push velocity,
and a kick's effect is already in the critic's base linear velocity.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim.kinematics import FootKinematics

HEIGHT_SCALE = 10.0  # swing heights are ~0.1 m: x10 puts them beside the other O(1) inputs


class PrivilegedObs:
    """Computes the extra critic columns for a batch of robots.

    Args:
        model: the environment's unmodified MjModel (feet kinematics, and nominal values of the fields
            a variant leaves alone).
        variants: the ``Dynamics`` of each model in the environment's bank (``A1Env._variants``).
        randomization: the ranges that set the scaling (``SimConfig.randomization``).
    """

    def __init__(self, model, variants: list[dyn.Dynamics], randomization: dyn.Randomization):
        self.feet = FootKinematics(model)
        # constant per model of the bank, so computed once: (bank, 8)
        self.params = randomization.scale(np.stack([dyn.parameters(v, model) for v in variants]))

    def __call__(self, model_idx: np.ndarray, contact: np.ndarray, qpos: np.ndarray) -> np.ndarray:
        """(N, 16) columns for robots on bank models ``model_idx``, with contacts (N, 4) and qpos (N, nq)."""
        return np.concatenate([self.params[model_idx], contact.astype(float),
                               self.feet.sole_heights(qpos) * HEIGHT_SCALE], axis=1)
