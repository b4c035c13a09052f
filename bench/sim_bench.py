"""Simulation benchmark (prints ratios; not a timed test).

1. Control steps per second of the batched environment (mujoco.rollout, 4 substeps) beside the
   raw ``mj_step`` rate of the same model on one core (divided by 4 substeps): the ratio is the
   cost of batching, observations and rewards.
2. Seconds per PPO iteration (24 steps per env) for a few batch sizes, collection and update.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np


def raw_rate(seconds: float = 3.0) -> float:
    import mujoco

    from saytap_eval.sim.config import DEFAULT_POSE
    from saytap_eval.sim.model import load_model

    m = load_model()
    d = mujoco.MjData(m)
    d.qpos[2], d.qpos[3] = 0.32, 1.0
    d.qpos[7:] = d.ctrl[:] = DEFAULT_POSE
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        mujoco.mj_step(m, d, nstep=100)
        n += 100
    return n / (time.perf_counter() - t0)


def env_rate(num_envs: int, nthread: int, steps: int = 40) -> float:
    from saytap_eval.sim.config import default_config
    from saytap_eval.sim.env import A1Env

    env = A1Env(replace(default_config(), num_envs=num_envs, nthread=nthread))
    rng = np.random.default_rng(0)
    acts = rng.normal(0, 0.5, (steps, num_envs, 12))
    env.step(acts[0])
    t0 = time.perf_counter()
    for a in acts:
        env.step(a)
    return steps * num_envs / (time.perf_counter() - t0)


def ppo_iteration(num_envs: int, iterations: int = 3, torch_threads: int = 1) -> float:
    import tempfile
    from pathlib import Path

    from saytap_eval.sim.train.ppo import train

    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        train(Path(d), num_envs, iterations, torch_threads=torch_threads, checkpoint_every=iterations, say=lambda *a: None)
        return (time.perf_counter() - t0) / iterations


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, nargs="+", default=[256, 1024])
    ap.add_argument("--ppo", action="store_true", help="also time PPO iterations")
    args = ap.parse_args()
    raw = raw_rate()
    print(f"raw mj_step: {raw:,.0f} physics steps/s on one core = {raw / 4:,.0f} control steps/s (4 substeps)")
    print(f"{'envs':>6} {'threads':>7} {'ctrl steps/s':>13} {'ratio to raw/4':>15}")
    for n in args.envs:
        for th in (1, 2):
            r = env_rate(n, th)
            print(f"{n:>6} {th:>7} {r:>13,.0f} {r / (raw / 4):>15.2f}")
    if args.ppo:
        for n in args.envs:
            for tt in (1, 2):
                print(f"PPO iteration, {n} envs x 24 steps, torch threads {tt}: {ppo_iteration(n, torch_threads=tt):.2f} s")


if __name__ == "__main__":
    main()
