"""The controller boundary: one small abstract class a controller implements, and a tiny fake.

A :class:`Controller` is anything the closed loop can run. A learned :class:`Policy` maps a batch
of observations to joint-target actions and the simulator (``sim.rollout``) steps the robots with
them; a :class:`ReferenceController` (model-based) drives the physics itself and returns the same
measured arrays. Imports: numpy and the sim core only.
"""

from __future__ import annotations

import abc

import numpy as np

from saytap_eval.sim.a1 import ACT_DIM
from saytap_eval.sim.obs import PAPER, ObsOptions


class Controller(abc.ABC):  # noqa: B024  (a marker base: Policy and ReferenceController add the methods)
    """What the closed loop runs: a name and a description for the run's records."""

    name = "controller"

    def describe(self) -> dict:
        return {"policy": self.name}


class ReferenceController(Controller):
    """A controller that steps the simulator itself (it needs more than a policy's observation)."""

    @abc.abstractmethod
    def rollout(self, templates: list, seconds: float, seed: int, dynamics, progress=None) -> dict:
        """The raw arrays ``sim.rollout.rollout`` returns, for the same templates, seed and dynamics."""


class Policy(Controller):
    """Maps a batch of observations (N, ``obs.dim``; the paper's 65) to actions (N, 12).

    ``obs`` is the observation the policy expects; the evaluation builds its environment with it.
    """

    name = "policy"
    obs: ObsOptions = PAPER

    @abc.abstractmethod
    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions for a batch of observations."""


class ZeroPolicy(Policy):
    """Holds the default pose (action 0). A test double and a reference point in benchmarks."""

    name = "zero"

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((len(obs), ACT_DIM), dtype=np.float32)
