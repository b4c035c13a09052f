"""The reference controller as the closed loop sees it: ``mpc`` in the controller registry."""

from __future__ import annotations

import os

from saytap_eval.sim.controllers.base import ReferenceController
from saytap_eval.sim.controllers.mpc.params import MPCParams, settings, settings_id
from saytap_eval.sim.controllers.mpc.rollout import rollout


class MPCReference(ReferenceController):
    """Convex MPC over the template's own contact schedule (issue 19), one robot per template.

    It reads the simulator's true base state and the model's friction, mass and joint damping
    (a reference, not a robot's controller: its card says so). Templates are split over
    ``processes`` worker processes (default: the machine's cores, at most 2 per the 2-core budget
    unless ``SAYTAP_MPC_PROCESSES`` says otherwise); each template's noise is seeded on its own.
    """

    name = "mpc"

    def __init__(self, params: MPCParams | None = None, processes: int | None = None):
        self.params = params or MPCParams()
        env = os.environ.get("SAYTAP_MPC_PROCESSES")
        self.processes = processes or (int(env) if env else min(2, os.cpu_count() or 1))

    def rollout(self, templates: list, seconds: float, seed: int, dynamics, progress=None) -> dict:
        raw = rollout(templates, seconds, seed, dynamics, self.params, processes=self.processes)
        if progress is not None:
            progress(raw["horizon"], raw["horizon"])
        return raw

    def describe(self) -> dict:
        """Its name and kind, and every setting it walks with (``params.settings``) with their id:
        a run folder records them, since a default may change between two runs."""
        values = settings(self.params)
        return {"policy": self.name, "path": None, "iterations": None, "env_steps": None,
                "kind": "reference (convex MPC, true base state)", "settings_id": settings_id(values),
                "settings": values}
