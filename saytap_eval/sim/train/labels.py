"""Teacher labels for distillation (issue 20): collection in worker processes, and the data set on disk.

A worker (:func:`collect`) runs one environment of robots that execute the teacher's action with
probability ``beta`` and the student's otherwise; the teacher labels every visited state.
:func:`collect_round` runs ``DistillConfig.workers`` of them; a round's labels are stored as
``data/round_<r>.npz`` in the run folder, which :func:`read_labels` reads back.

mujoco and torch are imported inside the workers (spawned processes), not at import.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.config import SimConfig
from saytap_eval.sim.train.teacher import TeacherSettings

if TYPE_CHECKING:
    from saytap_eval.sim.train.distill import DistillConfig

DROP_BEFORE_FALL = 25
"""Control steps (0.5 s) of a robot's data dropped before each of its falls (``DistillConfig.drop_before_fall``)."""


# -- collection (one worker process) ------------------------------------------------------------
def collect(sim: SimConfig, seed: int, labels: int, beta: float, student: dict | None, hidden,
            teacher: TeacherSettings | None = None, drop_before_fall: int = DROP_BEFORE_FALL,
            mined: dict | None = None, mine_share: float = 0.0) -> dict:
    """Run one environment until ``labels`` states are labelled; the data and the rollout's stats.

    ``teacher``: the teacher's settings (None: ``TeacherSettings()``, the reference's params held
    position on stands only; ``DistillConfig.teacher`` is the distillation's). ``mined``: hard
    draws by family (``mining.screen``) that new episodes get with probability ``mine_share``
    (``A1Env.mix_in``), the first episodes included.
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import torch
    from threadpoolctl import threadpool_limits

    from saytap_eval.sim.controllers.policy import build_mlp, double_pass
    from saytap_eval.sim.env import A1Env
    torch.set_num_threads(1)
    env = A1Env(replace(sim, seed=seed))
    if mined and mine_share:
        env.mix_in(mined, mine_share)
        env.reset(np.arange(env.N))  # the first episodes draw from the pool too
    teacher = (teacher or TeacherSettings()).build(sim.obs)
    teacher.bind(env)
    mlp = None
    if student is not None and beta < 1.0:
        mlp = build_mlp(in_dim=sim.obs.dim, hidden=tuple(hidden))
        mlp.load_state_dict({k: torch.as_tensor(v) for k, v in student.items()})
        mlp.eval()
    rng = np.random.default_rng([seed, 7])
    steps = -(-labels // env.N)
    obs_buf = np.empty((steps * env.N, sim.obs.dim), np.float32)
    act_buf = np.empty((steps * env.N, 12), np.float32)
    keep = np.ones((steps, env.N), dtype=bool)
    agree = falls = ends = 0
    obs, _ = env.observe()
    t0 = time.time()
    with threadpool_limits(1, "blas"):
        for s in range(steps):
            label = teacher.act(obs)
            keep[s] &= ~teacher.abstaining  # a template the teacher fell on alone: no labels (``abstain``)
            act = label
            if mlp is not None:
                with torch.inference_mode():
                    mine = double_pass(mlp, torch.as_tensor(obs), sim.obs.actor).numpy()
                use_teacher = rng.random(env.N) < beta
                act = np.where(use_teacher[:, None], label, mine)
            obs_buf[s * env.N:(s + 1) * env.N] = obs
            act_buf[s * env.N:(s + 1) * env.N] = label
            obs, _, _, done, info = env.step(act)
            agree += int((info["contact"] == info["desired"]).sum())
            falls += int(info["fell"].sum())
            ends += int(done.sum())
            # the last drop_before_fall steps before a fall: taken as past saving, their labels of no use
            keep[max(0, s - drop_before_fall + 1):s + 1, info["fell"]] = False  # 0: an empty slice
    n = steps * env.N
    kept = keep.reshape(-1)
    return {"obs": obs_buf[kept], "act": act_buf[kept], "agreement": agree / (4 * n), "falls": falls,
            "episodes": ends, "steps": n, "dropped": int(n - kept.sum()), "wall_s": time.time() - t0,
            "teacher_failures": teacher.failures, "screened": teacher.screened, "declined": teacher.declined}


def _collect_job(args):
    return collect(*args)


def collect_round(cfg: DistillConfig, r: int, student: dict | None, mined: dict | None = None) -> dict:
    """One round's labels from ``cfg.workers`` processes (spawned: torch and fork do not mix);
    ``mined``: the round's hard draws (``collect``)."""
    per = -(-cfg.labels_per_round // cfg.workers)
    jobs = [(cfg.sim, cfg.seed * 1000 + 10 * r + w, per, cfg.betas[r], student, cfg.hidden, cfg.teacher,
             cfg.drop_before_fall, mined, cfg.mine_share) for w in range(cfg.workers)]
    if cfg.workers == 1:
        parts = [_collect_job(jobs[0])]
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(cfg.workers) as pool:
            parts = pool.map(_collect_job, jobs)
    steps = sum(p["steps"] for p in parts)
    return {"obs": np.concatenate([p["obs"] for p in parts]), "act": np.concatenate([p["act"] for p in parts]),
            "agreement": sum(p["agreement"] * p["steps"] for p in parts) / steps,
            "falls": sum(p["falls"] for p in parts), "episodes": sum(p["episodes"] for p in parts), "steps": steps,
            "collect_s": max(p["wall_s"] for p in parts), "teacher_failures": sum(p["teacher_failures"] for p in parts),
            "dropped": sum(p["dropped"] for p in parts), "screened": sum(p["screened"] for p in parts),
            "declined": sum(p["declined"] for p in parts)}


def read_labels(out: Path, rounds: int | None = None) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Observations and labels of a run's rounds 0 .. rounds-1 (all its ``data/round_<r>.npz``: None),
    one array per round."""
    if rounds is None:
        rounds = len(list(Path(out).glob("data/round_*.npz")))
    paths = [Path(out) / "data" / f"round_{j}.npz" for j in range(rounds)]
    missing = [p.name for p in paths if not p.is_file()]
    if missing:
        # the labels are not committed (they stay on the machine that made them), so a checkout or a
        # new machine holds the checkpoint without them: say so instead of a bare FileNotFoundError
        raise UsageError(f"{out}: its labels {', '.join(missing)} are missing under data/ (labels stay on the "
                         f"machine that made them); rounds 0..{rounds - 1} are needed: rerun the distillation "
                         "into a new --out, or restore its data/ folder")
    parts = [np.load(p, allow_pickle=False) for p in paths]
    return [d["obs"] for d in parts], [d["act"] for d in parts]


def borrowed_labels(cfg: DistillConfig) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The labels of ``cfg.data_from`` (none without it), checked against this run's observation width."""
    if not cfg.data_from:
        return [], []
    src = Path(cfg.data_from)
    if not list(src.glob("data/round_*.npz")):
        raise UsageError(f"--data-from {src}: no data/round_<r>.npz there (labels stay on the machine that made them)")
    obs, act = read_labels(src)
    if obs[0].shape[1] != cfg.sim.obs.dim:
        raise UsageError(f"--data-from {src}: its observations have {obs[0].shape[1]} values, this run's "
                         f"{cfg.sim.obs.dim} (give the same --look-ahead, --history and phase input)")
    return obs, act
