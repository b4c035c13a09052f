"""The controller boundary: one small abstract class a controller implements, and a tiny fake.

A :class:`Policy` maps a batch of observations to joint-target actions; the simulator
(``sim.rollout``) steps the robots with them. Imports: numpy and the sim core only.
"""

from __future__ import annotations

import abc

import numpy as np

from saytap_eval.sim.a1 import ACT_DIM
from saytap_eval.sim.obs import PAPER, ObsOptions


class Policy(abc.ABC):
    """Maps a batch of observations (N, ``obs.dim``; the paper's 65) to actions (N, 12).

    ``obs`` is the observation the policy expects; the evaluation builds its environment with it.
    """

    name = "policy"
    obs: ObsOptions = PAPER

    @abc.abstractmethod
    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions for a batch of observations."""

    def describe(self) -> dict:
        return {"policy": self.name}


class ZeroPolicy(Policy):
    """Holds the default pose (action 0). A test double and a reference point in benchmarks."""

    name = "zero"

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((len(obs), ACT_DIM), dtype=np.float32)
