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
from saytap_eval.sim.rollout import TO_SAYTAP, _one_torch_thread, policy_eval_config, walked


@dataclass
class Replay:
    """One robot's re-run: ``qpos`` (steps + 1, nq) at the start of each step and after the last;
    ``realized`` (4, steps) contacts after each step, SayTap order; ``status`` ok / fell / unstable.
    A robot that fell also has ``after_fall``: what its body did in the next ``tail_s`` seconds with
    the joint targets of its last step held (the environment resets a fallen robot, so this is drawn
    for the picture only, never measured)."""

    qpos: np.ndarray
    realized: np.ndarray
    steps: int
    status: str
    after_fall: np.ndarray | None = None  # (tail, nq) poses after a fall, see ``replay``
    after_fall_contacts: np.ndarray | None = None  # (4, tail), SayTap order


def replay(templates: list[Template], policy: Controller, seconds: float, seed: int = 0, dynamics=None,
           max_steps: list[int] | None = None, tail_s: float = 0.0) -> list[Replay]:
    """Roll out ``templates`` (one robot each) and keep every pose.

    Args:
        templates: the templates, each with its velocity.
        policy: a learned :class:`Policy` (a reference controller steps its own physics and keeps no poses).
        seconds: the closed loop's horizon (the run's ``sim_seconds``).
        seed: the closed loop's initial-state seed.
        dynamics: the closed loop's preset (name or Dynamics).
        max_steps: stop once every robot has reached its own count (the end of its clip); None runs the horizon.
        tail_s: seconds of ``after_fall`` for a robot that fell (0: none).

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
        walks, _ = walked(list(templates), policy)  # a declined template is filmed as the stand it was walked as
        env = A1Env(policy_eval_config(policy, n, seed), walks, dyn.resolve(dynamics))
        nq = env.nq
        qpos = np.full((n, H + 1, nq), np.nan)
        realized = np.zeros((n, 4, H), dtype=np.uint8)
        alive = np.ones(n, dtype=bool)
        status = np.array(["ok"] * n, dtype=object)
        steps = np.zeros(n, dtype=int)
        fall_state: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        obs, _ = env.observe()
        for k in range(H):
            live = alive.copy()
            qpos[live, k] = env.state[live, 1:1 + nq]
            before = env.state.copy()
            with np.errstate(all="ignore"):
                act = policy.act(obs)
            act = np.where(np.isfinite(act), act, 0.0)
            targets = env.default + env.cfg.action_scale * np.clip(act, -100.0, 100.0)
            obs, _, _, _, info = env.step(act)
            for i in np.flatnonzero(live & info["fell"] & ~info["unstable"]):
                fall_state[int(i)] = (before[i], targets[i])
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
    tail = int(round(tail_s * CONTROL_HZ))
    for i in range(n):
        m = int(steps[i])
        q = qpos[i, : m + 1].copy()
        after = contacts = None
        if i in fall_state and tail > 0:
            poses, contacts = _after_fall(env, i, *fall_state[i], tail + 1)
            q[m], after, contacts = poses[0], poses[1:], contacts[:, 1:]
        if not np.isfinite(q[m]).all():  # fell at step m: the environment reset it; hold the last pose
            q[m] = q[m - 1]
        out.append(Replay(q, realized[i, :, :m], m, str(status[i]), after, contacts))
    return out


def _after_fall(env: A1Env, i: int, state: np.ndarray, targets: np.ndarray, steps: int):
    """Step robot ``i``'s physics on from ``state`` (the start of its fall step) with ``targets``
    held: (steps, nq) poses after each control step and (4, steps) foot contacts, SayTap order."""
    import mujoco

    model = env.models[i]
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    data.ctrl[:] = targets
    poses = np.empty((steps, env.nq))
    contacts = np.zeros((4, steps), dtype=np.uint8)
    for k in range(steps):
        for _ in range(env.cfg.substeps):
            mujoco.mj_step(model, data)
        poses[k] = data.qpos
        contacts[:, k] = (data.sensordata[0:4] > env.cfg.contact_threshold)[TO_SAYTAP]
    return poses, contacts
