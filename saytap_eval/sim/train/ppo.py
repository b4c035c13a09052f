"""PPO training of the contact-pattern controller with rsl-rl-lib 5.x (paper App. C).

PPO settings are legged_gym's (``config.PPOConfig``: lr 1e-3 adaptive with desired KL 0.01, 5 epochs,
4 mini-batches, 24 steps per env, gamma 0.99, lambda 0.95, clip 0.2, entropy 0.01, value coef 1,
grad norm 1, init std 1). torch's threads are set explicitly: with torch's default 2 threads a PPO
update slowed 15-50x here whenever the other core was busy. ``PPOConfig.bf16`` runs the update under
CPU bf16 autocast (fp32 master weights and optimizer); measured here it was slower (2.9 s vs 1.2 s
per update at 512 robots, bench/RESULTS.md), so it is off by default.
A run may start from another run's checkpoint (``init_from``: controller v2 is fine-tuned from the
paper controller); progress.csv then counts this run's iterations and meta.json names the start.
A start trained with other observation options (look-ahead, phase input, privileged critic) has
its input layers re-indexed first (widen.py). The environment's options travel with the weights: ``meta["config"]``
is the whole ``SimConfig``, which ``MLPPolicy`` reads back (policy.py).
"""

from __future__ import annotations

import csv
import json
import os
import platform
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.config import MACHINE_FIELDS, PPOConfig, SimConfig, default_config
from saytap_eval.sim.controllers.policy import HIDDEN
from saytap_eval.sim.env import A1Env
from saytap_eval.sim.train.warm_start import load_checkpoint, load_into, load_start

RUNNER_ONLY = ("num_steps_per_env", "bf16", "init_std")
PPO_MACHINE_FIELDS = ("bf16",)  # the update's arithmetic, not its settings


def plain_dict(x) -> dict:
    """A dataclass as JSON-plain values (tuples as lists), as meta.json and distill.json hold them."""
    return json.loads(json.dumps(asdict(x)))


def _filled(got, default):
    """``got`` with what it lacks taken from ``default``, into nested dicts (reward scales, randomization)."""
    if isinstance(got, dict) and isinstance(default, dict):
        return {**default, **{k: _filled(v, default.get(k)) for k, v in got.items()}}
    return got


def config_difference(meta: dict, sim: SimConfig, ppo: PPOConfig | None = None, this: str = "this run's") -> str | None:
    """Why the run described by ``meta`` (its meta.json) did not train with ``sim`` (and ``ppo``), or None.

    A field the stored run lacks is older than its option, so that run had the option's default (the
    card reads old runs so too). Machine fields (robots, threads, bf16) may change between stops.
    """
    for name, want, got_all, skip in (("", sim, meta.get("config", {}), MACHINE_FIELDS),
                                      ("PPO ", ppo, meta.get("ppo"), PPO_MACHINE_FIELDS)):
        if want is None or got_all is None:
            continue
        default = plain_dict(type(want)())
        for k, v in plain_dict(want).items():
            got = _filled(got_all.get(k, default.get(k)), default.get(k))
            if k not in skip and got != v:
                return f"its {name}{k} is {json.dumps(got)}, {this} {json.dumps(v)}"
    return None


def runner_config(ppo: PPOConfig | None = None) -> dict:
    """The flat rsl_rl 5.x runner config; actor and critic are MLPModels (the actor with the double pass)."""
    ppo = ppo or PPOConfig()
    algorithm = {"class_name": "PPO", **{k: v for k, v in asdict(ppo).items() if k not in RUNNER_ONLY}}
    dist = {"class_name": "GaussianDistribution", "init_std": ppo.init_std, "std_type": "scalar"}
    return {
        "num_steps_per_env": ppo.num_steps_per_env, "save_interval": 10**9, "check_for_nan": True,
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": algorithm,
        "actor": {"class_name": "saytap_eval.sim.train.rsl_models:DoublePassMLPModel", "hidden_dims": list(HIDDEN),
                  "activation": "elu", "obs_normalization": False, "distribution_cfg": dist},
        "critic": {"class_name": "MLPModel", "hidden_dims": list(HIDDEN), "activation": "elu", "obs_normalization": False},
    }


def _empty_stats(n_families: int) -> dict:
    return {"reward": 0.0, "contact": 0.0, "lin_vel": 0.0, "falls": 0, "steps": 0, "ep_len": [],
            "fam_contact": np.zeros(n_families), "fam_steps": np.zeros(n_families)}


def make_vec_env(cfg: SimConfig):
    import torch
    from rsl_rl.env import VecEnv
    from tensordict import TensorDict

    class A1VecEnv(VecEnv):
        """rsl_rl's VecEnv over A1Env; resets finished robots inside ``step``."""

        def __init__(self):
            self.env = A1Env(cfg)
            # spread time-outs over the episode, as legged_gym's init_at_random_ep_len does
            self.env.episode_len[:] = self.env.rng.integers(0, cfg.episode_steps, cfg.num_envs)
            self.num_envs, self.num_actions = cfg.num_envs, 12
            self.max_episode_length = cfg.episode_steps
            self.episode_length_buf = torch.zeros(cfg.num_envs, dtype=torch.long)
            self.device, self.cfg = "cpu", asdict(cfg)
            self.stats = _empty_stats(len(self.env.families))
            self._obs = self._pack(*self.env.observe())

        def _pack(self, obs, critic):
            return TensorDict({"policy": torch.from_numpy(obs), "critic": torch.from_numpy(critic)}, batch_size=[self.num_envs])

        def get_observations(self):
            return self._obs

        def step(self, actions):
            lens = self.env.episode_len.copy()
            obs, critic, rew, done, info = self.env.step(actions.detach().cpu().numpy())
            self._obs = self._pack(obs, critic)
            self.episode_length_buf = torch.from_numpy(self.env.episode_len.astype(np.int64))
            s = self.stats
            s["reward"] += float(rew.sum()); s["steps"] += len(rew)
            s["contact"] += float((1 - info["terms"]["contact"]).sum()); s["lin_vel"] += float(info["terms"]["lin_vel"].sum())
            s["falls"] += int(info["fell"].sum())
            s["ep_len"] += (lens[done] + 1).tolist()
            agree = 1 - info["terms"]["contact"]
            s["fam_contact"] += np.bincount(info["family"], weights=agree, minlength=len(self.env.families))
            s["fam_steps"] += np.bincount(info["family"], minlength=len(self.env.families))
            extras = {"time_outs": torch.from_numpy(info["timeout"]),
                      "log": {"/contact_agreement": float((1 - info["terms"]["contact"]).mean())}}
            return self._obs, torch.from_numpy(rew), torch.from_numpy(done.astype(np.int64)), extras

        def pop_stats(self) -> dict:
            s, n = self.stats, max(1, self.stats["steps"])
            out = {"step_reward": s["reward"] / n, "contact_agreement": s["contact"] / n, "lin_vel_reward": s["lin_vel"] / n,
                   "falls": s["falls"], "mean_episode_len": float(np.mean(s["ep_len"])) if s["ep_len"] else float("nan")}
            for f, c, k in zip(self.env.families, s["fam_contact"], s["fam_steps"]):
                out[f"contact_{f.lower()}"] = float(c / k) if k else float("nan")
            self.stats = _empty_stats(len(self.env.families))
            return out

    return A1VecEnv()


def export_policy(runner, path: Path, meta: dict) -> None:
    """Ship only the actor MLP's weights (plus metadata); ``MLPPolicy`` rebuilds it without rsl_rl."""
    import torch

    actor = runner.alg.get_policy()
    torch.save({"mlp": {k: v.detach().cpu() for k, v in actor.mlp.state_dict().items()}, "hidden": list(HIDDEN),
                "meta": meta}, path)


def _bf16_update(alg) -> None:
    """Run ``alg.update`` under CPU bf16 autocast; parameters, gradients and Adam state stay fp32."""
    import torch

    update = alg.update

    def wrapped(*a, **k):
        with torch.autocast("cpu", dtype=torch.bfloat16):
            return update(*a, **k)

    alg.update = wrapped


def train(out: Path, num_envs: int, iterations: int, resume: bool = False, torch_threads: int = 1,
          checkpoint_every: int = 25, sim: SimConfig | None = None, say=print, max_minutes: float | None = None,
          ppo: PPOConfig | None = None, init_from: Path | None = None, prepare=None) -> dict:
    """Train (or continue) a controller in ``out``; returns the final metrics row.

    Stops after ``iterations`` in total, or at the first checkpoint past ``max_minutes`` of wall time.
    ``init_from`` (a checkpoint.pt) gives a fresh run its starting weights and optimizer state.
    ``prepare(runner, done_iterations, resumed)``, if given, runs once the runner holds its start
    (a fine-tune loads an actor or attaches a loss term there); a dict it returns on a fresh run is
    recorded as the run's start (``meta.json``'s ``init_from``).
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import torch
    from rsl_rl.runners import OnPolicyRunner

    torch.set_num_threads(torch_threads)
    sim = replace(sim or default_config(), num_envs=num_envs)
    ppo = ppo or PPOConfig()
    if resume and (out / "checkpoint.pt").exists() and (out / "meta.json").exists():
        # before any work: resuming under other settings would silently train a different run
        why = config_difference(json.loads((out / "meta.json").read_text()), sim, ppo)
        if why:
            raise UsageError(f"cannot resume {out}: {why}; give the options it was trained with "
                             "(its meta.json), or train into another --out")
    out.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(sim.seed)
    venv = make_vec_env(sim)
    runner = OnPolicyRunner(venv, runner_config(ppo), log_dir=None, device="cpu")
    runner.alg.actor.obs_opts = sim.obs.actor  # the double pass's mirror (a history is not in the width)
    if ppo.bf16:
        _bf16_update(runner.alg)
    ckpt, progress = out / "checkpoint.pt", out / "progress.csv"
    done_iters, wall_before = 0, 0.0
    start_meta: dict = {}
    resumed = bool(resume and ckpt.exists())
    if resumed:
        infos = load_into(runner, load_checkpoint(ckpt))  # weights_only: not runner.load, which unpickles
        done_iters, wall_before = int(infos.get("iterations", 0)), float(infos.get("wall_s", 0.0))
        start_meta = infos.get("init_from") or {}
        say(f"resumed from {ckpt} at iteration {done_iters}")
    else:
        if progress.exists():
            progress.unlink()
        if init_from is not None:
            infos, src_obs = load_start(runner, Path(init_from), sim.obs)
            start_meta = {"checkpoint": str(init_from), "iterations": int(infos.get("iterations", 0)),
                          "env_steps": int(infos.get("iterations", 0)) * 24 * int(infos.get("num_envs", num_envs))}
            if src_obs != sim.obs:
                start_meta["obs"] = src_obs.as_dict()  # its input layers were re-indexed to this run's
            say(f"starting from {init_from} (iteration {start_meta['iterations']} of that run"
                + (f"; its observation, {src_obs.describe()}, adapted to {sim.obs.describe()})" if src_obs != sim.obs
                   else ")"))
    if prepare is not None:
        got = prepare(runner, done_iters, resumed)
        if got and not resumed:
            start_meta = got
    start = time.time()
    row: dict = {}
    fields = ["iteration", "env_steps", "wall_s", "step_reward", "contact_agreement", "lin_vel_reward", "falls",
              "mean_episode_len", "action_std", "iter_s"] + [f"contact_{f.lower()}" for f in venv.env.families]
    steps_per_iter = ppo.num_steps_per_env * num_envs
    while done_iters < iterations:
        chunk = min(checkpoint_every, iterations - done_iters)
        for _ in range(chunk):
            t0 = time.time()
            runner.learn(num_learning_iterations=1)
            done_iters += 1
            row = dict(iteration=done_iters, env_steps=done_iters * steps_per_iter,
                       wall_s=round(wall_before + time.time() - start, 1), **venv.pop_stats(),
                       action_std=float(runner.alg.get_policy().output_std.detach().mean()), iter_s=round(time.time() - t0, 2))
            new = not progress.exists()
            with open(progress, "a", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=fields)
                if new:
                    w.writeheader()
                w.writerow({k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()})
            say(f"it {done_iters}/{iterations}  reward/step {row['step_reward']:.4f}  contact {row['contact_agreement']:.3f}  "
                f"vel {row['lin_vel_reward']:.3f}  ep_len {row['mean_episode_len']:.0f}  std {row['action_std']:.2f}  "
                f"{row['iter_s']:.1f}s/it")
        infos = {"iterations": done_iters, "wall_s": wall_before + time.time() - start, "num_envs": num_envs,
                 "init_from": start_meta}
        runner.save(str(ckpt), infos=infos)
        meta = {"iterations": done_iters, "env_steps": done_iters * steps_per_iter, "num_envs": num_envs,
                "wall_s": round(infos["wall_s"], 1), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                "torch_threads": torch_threads, "config": asdict(sim), "ppo": asdict(ppo), "init_from": start_meta}
        export_policy(runner, out / "policy.pt", meta)
        (out / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        if max_minutes is not None and time.time() - start > max_minutes * 60:
            say(f"stopping at iteration {done_iters}: wall-time budget of {max_minutes:g} min reached")
            break
    return row
