"""Roll templates out under ``MPCController`` and return ``saytap_eval.sim.rollout.rollout``'s raw dict.

Same conventions as the policy rollout (both record with ``sim.record.RawRecorder``): desired/realized
in SayTap order, uint8 (N, 4, H); realized is the foot touch sensor > the environment's
contact_threshold at the end of each control step (the sensor of the last physics step, as
``mujoco.rollout`` records it); vx the base-frame forward velocity after the step; pose (position,
yaw) read at the START of each step; fell = trunk below min_height or an unstable state
(non-finite, |qvel| > 1e3); a fallen robot is not stepped again.
Initial states, models (dynamics presets applied) and push schedules come from ``A1Env`` built
with ``eval_config`` for the same templates and seed, so they are exactly the policy's; robots
are stepped in lock-step so that ``Pushes.kicks`` sees the same per-robot timers as in the env.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ
from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim.env import quat_rotate_inv
from saytap_eval.sim.record import RawRecorder


def _run(templates, seconds: float, seed: int, dynamics, params, timing: dict | None = None) -> dict:
    from threadpoolctl import threadpool_limits

    # The QP's matrices are small (about 73 x 73): a multi-threaded BLAS only fights for the cores
    # (measured: 21 ms vs 4.1 ms per control step on the 2-core machine).
    with threadpool_limits(limits=1, user_api="blas"):
        return _run_one_thread(templates, seconds, seed, dynamics, params, timing)


def _run_one_thread(templates, seconds: float, seed: int, dynamics, params, timing: dict | None = None) -> dict:
    import mujoco

    from saytap_eval.sim.config import eval_config
    from saytap_eval.sim.controllers.mpc.controller import MPCController
    from saytap_eval.sim.env import A1Env

    preset = dyn.resolve(dynamics)
    n, H = len(templates), int(round(seconds * CONTROL_HZ))
    cfg = eval_config(num_envs=n, seed=seed)
    env = A1Env(cfg, fixed_templates=list(templates), dynamics=preset)
    datas, ctrls = [], []
    for i, t in enumerate(templates):
        m = env.models[i]
        d = mujoco.MjData(m)
        mujoco.mj_setState(m, d, env.state[i], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        c = MPCController(m, t, params)
        c.reset(d)
        datas.append(d)
        ctrls.append(c)
    rec = RawRecorder(templates, H)
    pushed = np.array([env._pushed[env.model_idx[i]] for i in range(n)], dtype=bool) if n else np.zeros(0, bool)
    for k in range(H):
        kicks = env.pushes.kicks(pushed) if env.pushes is not None else None
        for i in rec.live():
            d, c = datas[i], ctrls[i]
            rec.pose(k, i, d.qpos)
            if kicks is not None:
                d.qvel[0:2] += kicks[i]
            c.step(d, k)
            vx = quat_rotate_inv(d.qpos[None, 3:7], d.qvel[None, 0:3])[0, 0]
            unstable = not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()) or bool((np.abs(d.qvel) > 1e3).any())
            rec.after_step(k, i, vx, d.sensordata[0:4] > cfg.contact_threshold, unstable or d.qpos[2] < cfg.min_height,
                           unstable)
        if not rec.any_alive():
            break
    if timing is not None:
        for c in ctrls:
            for key, val in c.timing.items():
                timing[key] = timing.get(key, 0.0) + val
    return rec.as_dict()


def _worker(args):
    return _run(*args)


def _merge(parts: list[dict]) -> dict:
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0] if k != "horizon"}  # RawRecorder's arrays
    out["horizon"] = parts[0]["horizon"]
    return out


def rollout(templates, seconds: float = 10.0, seed: int = 0, dynamics=None, params=None, processes: int = 1,
            timing: dict | None = None) -> dict:
    """Run every template (one robot each) under the MPC; the raw dict of ``sim.rollout.rollout``.

    Args:
        templates: list of ``Template``.
        seconds: horizon (s).
        seed: initial-state noise and push schedules (per template, as in ``A1Env``).
        dynamics: a preset name or ``Dynamics`` (None or "nominal": the nominal model).
        params: ``MPCParams`` (None: defaults).
        processes: worker processes (templates are split in contiguous chunks; results do not
            depend on the split, since every template's noise is seeded on its own).
        timing: if a dict is given (processes == 1), accumulated seconds of QP build/solve/leg control.

    Returns:
        ``RawRecorder.as_dict()``: {"desired", "realized", "vx", "pos", "yaw", "tilt", "steps", "status", "horizon"}.
    """
    templates = list(templates)
    if processes <= 1 or len(templates) < 2:
        return _run(templates, seconds, seed, dynamics, params, timing)
    import multiprocessing as mp

    chunks = [c.tolist() for c in np.array_split(np.arange(len(templates)), processes) if len(c)]
    jobs = [([templates[i] for i in c], seconds, seed, dynamics, params) for c in chunks]
    # Spawned, not forked: proxsuite's solve runs an OpenMP region, and in workers forked from
    # `run`'s process (torch's libgomp loaded) it spun in that region: `run --interface all`'s 72
    # templates x 10 s did not end in 7 min forked; 2.5 min spawned, the whole run included
    # (2026-12-17; docs/controllers.md). A caller's script needs the usual `__main__` guard.
    with mp.get_context("spawn").Pool(len(jobs), initializer=_worker_signals) as pool:
        parts = pool.map(_worker, jobs)  # an interrupt in the parent leaves the block: terminate() ends the workers
    return _merge(parts)


def _worker_signals() -> None:
    """A worker ends on SIGTERM and leaves Ctrl-C to the parent: the parent's handlers (which raise to
    keep finished trials) would make a pool worker raise inside its task, and the pool start another."""
    import signal

    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
