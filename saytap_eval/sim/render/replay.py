"""Re-run chosen templates with the closed loop's controller, seed and dynamics, keeping every pose.

The closed loop (``sim.rollout``) keeps only the trunk's position; a picture needs every joint. This
is the same loop (same environment, observation, action clean-up and fall rule) recording the whole
qpos at the start of every control step, for a few templates: a template's rollout does not depend
on its batch (initial-state noise is seeded per template), so the contacts come out as the run
stored them, which the caller checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ
from saytap_eval.language.template import Template
from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim.controllers.base import Controller, Policy
from saytap_eval.sim.env import A1Env
from saytap_eval.sim.rollout import TO_SAYTAP, _one_torch_thread, policy_eval_config


@dataclass
class Replay:
    """One robot's re-run: ``qpos`` (steps + 1, nq) at the start of each step and after the last
    (the last row is the pose before the fall when it fell, the environment resets a fallen robot);
    ``realized`` (4, steps) contacts after each step, SayTap order; ``status`` ok / fell / unstable."""

    qpos: np.ndarray
    realized: np.ndarray
    steps: int
    status: str


def replay(templates: list[Template], policy: Controller, seconds: float, seed: int = 0, dynamics=None,
           max_steps: list[int] | None = None) -> list[Replay]:
    """Roll out ``templates`` (one robot each) and keep every pose.

    Args:
        templates: the templates, each with its velocity.
        policy: a learned :class:`Policy` (a reference controller steps its own physics and keeps no poses).
        seconds: the closed loop's horizon (the run's ``sim_seconds``).
        seed: the closed loop's initial-state seed.
        dynamics: the closed loop's preset (name or Dynamics).
        max_steps: stop once every robot has reached its own count (the end of its clip); None runs the horizon.

    Raises:
        TypeError: ``policy`` is not a learned policy.
    """
    if not isinstance(policy, Policy):
        raise TypeError(f"clips re-simulate a learned controller; {policy.describe().get('policy')} steps its own physics")
    n, H = len(templates), int(round(seconds * CONTROL_HZ))
    if n == 0:
        return []
    need = np.minimum(np.asarray(max_steps if max_steps is not None else [H] * n, dtype=int), H)
    with _one_torch_thread():
        env = A1Env(policy_eval_config(policy, n, seed), list(templates), dyn.resolve(dynamics))
        nq = env.nq
        qpos = np.full((n, H + 1, nq), np.nan)
        realized = np.zeros((n, 4, H), dtype=np.uint8)
        alive = np.ones(n, dtype=bool)
        status = np.array(["ok"] * n, dtype=object)
        steps = np.zeros(n, dtype=int)
        obs, _ = env.observe()
        for k in range(H):
            live = alive.copy()
            qpos[live, k] = env.state[live, 1:1 + nq]
            with np.errstate(all="ignore"):
                act = policy.act(obs)
            act = np.where(np.isfinite(act), act, 0.0)
            obs, _, _, _, info = env.step(act)
            realized[live, :, k] = info["contact"][live][:, TO_SAYTAP]
            steps[live] = k + 1
            status[live & info["unstable"]] = "unstable"
            status[live & info["fell"] & ~info["unstable"]] = "fell"
            alive &= ~info["fell"]
            # a robot still standing after its step: its pose now is the pose after that step
            keep = live & alive
            qpos[keep, k + 1] = env.state[keep, 1:1 + nq]
            alive &= steps < need  # its clip is covered: no longer recorded
            if not alive.any():
                break
    out = []
    for i in range(n):
        m = int(steps[i])
        q = qpos[i, : m + 1].copy()
        if not np.isfinite(q[m]).all():  # fell at step m: the environment reset it; hold the last pose
            q[m] = q[m - 1]
        out.append(Replay(q, realized[i, :, :m], m, str(status[i])))
    return out
