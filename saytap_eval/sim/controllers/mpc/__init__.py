"""Convex-MPC reference controller for the simulated Unitree A1 (Di Carlo et al. 2018).

Modules:
    schedule: the tiled template as a per-leg preview (stance/swing runs, phase).
    srb: single-rigid-body model, discretization and condensed QP building (numpy).
    qp: thin proxsuite (dense) wrapper with warm start.
    swing: Raibert footholds, swing curves and the swing/stance leg torque laws.
    plan: per-template geometry (support centroid, narrowed footholds, first-liftoff catch).
    params: ``MPCParams``, every tunable with the reason for it.
    controller: ``MPCController``, one robot, torques at the physics rate.
    rollout: ``rollout(templates, ...)`` -> the raw dict of ``saytap_eval.sim.rollout.rollout``.
    reference: ``MPCReference``, the controller registered as ``mpc`` (``sim.controllers.names``).

The stage costs are measured by ``bench/mpc_stages.py``. Rule: imports the sim core (a1, env,
config, dynamics, metrics) and the language core's constants and template; proxsuite and mujoco
inside functions.
"""

from saytap_eval.sim.controllers.mpc.controller import MPCController
from saytap_eval.sim.controllers.mpc.params import MPCParams
from saytap_eval.sim.controllers.mpc.reference import MPCReference
from saytap_eval.sim.controllers.mpc.rollout import rollout

__all__ = ["MPCController", "MPCParams", "MPCReference", "rollout"]
