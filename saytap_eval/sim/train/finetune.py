"""A short PPO fine-tune of a distilled student that keeps a cloning term (issue 20, "DAgger + PPO").

The student (a ``distill`` run's ``policy.pt``) starts as PPO's actor, with a small action noise;
the critic starts fresh and learns alone for ``critic_warmup`` iterations (the actor's gradients
are dropped), so that the first policy updates do not follow a random value function. After that
every PPO optimizer step also follows ``cloning_coef`` x the MSE between the actor's double pass
and the teacher's labels on a batch of the distillation's own data (its ``data/round_*.npz``): the
rewards can correct the student where the teacher's model is wrong, while the labels keep it near
the teacher elsewhere (as DAgger + RL fine-tunes do; the cloning gradient is added after PPO's
gradient clipping, so its weight is not clipped away).

Environment and rewards are the student's own (its ``meta["config"]``, the ``wide`` distribution
with dynamics randomization); PPO is ``config.PPOConfig`` with the fine-tune's learning rate,
entropy and initial noise. The run folder is a ``train`` run folder (``checkpoint.pt``,
``progress.csv``, ``policy.pt``, ``meta.json``), resumable the same way.

A fine-tuned student can be fine-tuned again (the PPO + DAgger alternation): its own folder holds
no labels, so ``labels_from`` names a distillation run whose labels the cloning term uses instead,
typically DAgger rounds started from that fine-tuned student (``distill --init-from``), whose
labels are the teacher's answers on the states it visits.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.config import MAX_HEIGHT_FLOOR, MAX_LOW_HEIGHT, MAX_TERMINATION, PPOConfig, sim_config_from
from saytap_eval.sim.dynamics import Randomization
from saytap_eval.sim.patterns import family_weights
from saytap_eval.sim.train import mining

MIN_HEIGHTS = (0.15, 0.3)
"""The fall heights a fine-tune may train with (m): the A1's trunk stands at about 0.3 m."""


@dataclass(frozen=True)
class FinetuneConfig:
    """A fine-tune.

    Attributes:
        iterations: PPO iterations in all (each ``num_envs`` x 24 steps).
        num_envs: robots.
        init_std: the action noise's initial standard deviation (PPO's default 1.0 would swamp
            the student's actions, whose typical size is 1-3).
        learning_rate: PPO's starting learning rate (adapted by KL as in training).
        entropy_coef: PPO's entropy bonus.
        critic_warmup: iterations in which only the critic learns.
        cloning_coef: weight of the cloning MSE beside PPO's loss.
        cloning_batch: labelled states per cloning term.
        max_label: labels clipped to +-this, as the distillation clipped them.
        termination: the environment's ``rewards.termination`` for the fine-tune (legged_gym's fall
            penalty, ``config.RewardScales``; 0: none, as the paper's rewards). It replaces the
            student's own, so a fine-tune of a fine-tune says its penalty again.
        min_height: the trunk height below which a fine-tune's robot has fallen (``SimConfig.min_height``;
            None: the student's own, App. C.3's 0.25 m unless it was fine-tuned with another; every
            evaluation keeps 0.25 m, ``eval_config``). A higher one
            ends the episodes of landings that sink near the judged height, a margin the fine-tune
            then learns to keep.
        low_height: the environment's ``rewards.low_height`` for the fine-tune (W x dt x the trunk's
            shortfall below ``height_floor``, 1 at the fall height; ``config.RewardScales``; 0: none).
            It replaces the student's own, as ``termination`` does.
        height_floor: where that penalty starts (``SimConfig.height_floor``, m; None: the default 0.28).
        friction_power: the environment's ``Randomization.friction_power`` for the fine-tune (None:
            the student's own).
        privileged_critic: the fresh critic also sees each robot's dynamics parameters, realized foot
            contacts and foot heights (``SimConfig.privileged_critic``, as v3 and v4 were trained;
            the actor's observation is unchanged; None: the student's own, off for a distillation).
        mine_share: hard draws (``mining.py``): the student is first walked on ``mine_draws``
            fresh training draws (one nominal episode each), and a new episode of the fine-tune gets
            one of those it fell on, of the family drawn, with this probability (prioritized replay
            of the templates it fails, as DAgger's ``mine_share``; the pool is screened once, from
            the starting student). 0 (the default): every episode a fresh draw.
        mine_draws: the draws the screen walks.
        mine_pool: what the screen walks: "training" (the student's distribution) or "stress"
            (``mining.stress_template``: templates no gait generator draws).
        family_boost: (family, factor) pairs for the fine-tune's draws (``SimConfig.family_boost``:
            its episodes and the hard-draw screen's); None: the student's own. It replaces the
            student's pairs, so a fine-tune that keeps them says them again.
        seed: environment and batch sampling (and the screen's draws).
    """

    iterations: int = 400
    num_envs: int = 512
    init_std: float = 0.3
    learning_rate: float = 3e-4
    entropy_coef: float = 0.0
    critic_warmup: int = 20
    cloning_coef: float = 1.0
    cloning_batch: int = 2048
    max_label: float = 12.0
    termination: float = 0.0
    min_height: float | None = None
    low_height: float = 0.0
    height_floor: float | None = None
    friction_power: float | None = None
    privileged_critic: bool | None = None
    mine_share: float = 0.0
    mine_draws: int = 1600
    mine_pool: str = "training"
    family_boost: tuple[tuple[str, float], ...] | None = None
    seed: int = 0

    def __post_init__(self):
        if self.iterations < 1 or self.num_envs < 1 or self.cloning_batch < 1:
            raise ValueError("iterations, num_envs and cloning_batch must be positive")
        if self.init_std <= 0 or self.learning_rate <= 0 or self.cloning_coef < 0 or self.critic_warmup < 0:
            raise ValueError("init_std and learning_rate must be positive; cloning_coef and critic_warmup not negative")
        if not -MAX_TERMINATION <= self.termination <= 0:
            raise ValueError(f"termination is a fall penalty in [-{MAX_TERMINATION:g}, 0], got {self.termination:g}")
        if self.min_height is not None and not MIN_HEIGHTS[0] <= self.min_height <= MIN_HEIGHTS[1]:
            raise ValueError(f"min_height is a trunk height in [{MIN_HEIGHTS[0]:g}, {MIN_HEIGHTS[1]:g}] m, "
                             f"got {self.min_height:g}")
        if not -MAX_LOW_HEIGHT <= self.low_height <= 0:
            raise ValueError(f"low_height is a penalty in [-{MAX_LOW_HEIGHT:g}, 0], got {self.low_height:g}")
        mining.check(self.mine_share, self.mine_draws, self.mine_pool)  # the distillation's rule
        if self.friction_power is not None:  # Randomization's own rule, refused before any simulation
            replace(Randomization(), friction_power=self.friction_power)
        if self.height_floor is not None and not MIN_HEIGHTS[0] < self.height_floor <= MAX_HEIGHT_FLOOR:
            raise ValueError(f"height_floor is a trunk height in ({MIN_HEIGHTS[0]:g}, {MAX_HEIGHT_FLOOR:g}] m, "
                             f"got {self.height_floor:g}")

    def ppo(self) -> PPOConfig:
        return replace(PPOConfig(), learning_rate=self.learning_rate, entropy_coef=self.entropy_coef,
                       init_std=self.init_std)


def default_config() -> FinetuneConfig:
    return FinetuneConfig()


def load_labels(distill_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    """The aggregated (observation, label) pairs of a distillation folder (``distill.read_labels``)."""
    from saytap_eval.sim.train.labels import read_labels

    obs, act = read_labels(distill_dir)
    if not obs:
        raise UsageError(f"{distill_dir}: no data/round_*.npz (the distillation's labels) to keep a cloning term on; "
                         "--labels-from names a distillation run whose labels to use")
    return np.concatenate(obs), np.concatenate(act)


class CloningTerm:
    """Adds the cloning gradient to every PPO optimizer step; drops the actor's gradient in warm-up.

    Wraps ``alg.update`` (to count iterations) and ``alg.optimizer.step`` (rsl_rl clips PPO's
    gradient, then steps: the cloning gradient joins between the two).
    """

    def __init__(self, obs: np.ndarray, act: np.ndarray, cfg: FinetuneConfig, done_iterations: int = 0):
        import torch

        self.x = torch.as_tensor(obs)
        self.y = torch.as_tensor(np.clip(act, -cfg.max_label, cfg.max_label))
        self.cfg, self.iteration = cfg, done_iterations
        self.rng = np.random.default_rng([cfg.seed, done_iterations])
        self.last_loss = float("nan")

    def attach(self, alg) -> None:
        import torch

        from saytap_eval.sim.controllers.policy import double_pass

        actor_params = [p for p in alg.actor.parameters()]
        mlp_params = list(alg.actor.mlp.parameters())
        update, step = alg.update, alg.optimizer.step

        def counted_update(*a, **k):
            out = update(*a, **k)
            self.iteration += 1
            return out

        def step_with_cloning(*a, **k):
            if self.iteration < self.cfg.critic_warmup:
                for p in actor_params:
                    p.grad = None  # Adam skips a parameter without a gradient
            elif self.cfg.cloning_coef > 0:
                idx = torch.as_tensor(self.rng.integers(0, len(self.x), self.cfg.cloning_batch))
                loss = torch.nn.functional.mse_loss(double_pass(alg.actor.mlp, self.x[idx], alg.actor.obs_opts), self.y[idx])
                grads = torch.autograd.grad(self.cfg.cloning_coef * loss, mlp_params)
                for p, g in zip(mlp_params, grads):
                    p.grad = g if p.grad is None else p.grad + g
                self.last_loss = float(loss.detach())
            return step(*a, **k)

        alg.update, alg.optimizer.step = counted_update, step_with_cloning


def finetune(out: Path, student: Path, cfg: FinetuneConfig | None = None, resume: bool = False,
             torch_threads: int = 2, say=print, max_minutes: float | None = None,
             labels: tuple[np.ndarray, np.ndarray] | None = None, labels_from: Path | None = None) -> dict:
    """Fine-tune the student folder's ``policy.pt`` (a distillation run, or a fine-tune of one) with
    PPO + cloning into ``out``.

    The cloning labels are the student folder's own (``data/round_*.npz``), or ``labels_from``'s (a
    distillation run folder); ``labels`` (observations, actions) replace both (tests pass a few).
    Returns PPO's last progress row.
    """
    import torch

    from saytap_eval.sim.controllers.policy import HIDDEN, safe_torch_load
    from saytap_eval.sim.train.ppo import train

    cfg = cfg or default_config()
    student = Path(student)
    saved = safe_torch_load(student / "policy.pt", "a distilled student")
    meta = saved.get("meta") or {}
    fine_tuned = bool((meta.get("init_from") or {}).get("student"))
    if not (str(meta.get("trainer", "")).startswith("distill") or fine_tuned):
        raise UsageError(f"{student}/policy.pt is not a distilled student or a fine-tune of one (its meta names no "
                         "distill trainer and no student it started from)")
    if list(saved.get("hidden") or []) != list(HIDDEN):
        raise UsageError(f"{student}/policy.pt has layers {saved.get('hidden')}; PPO's actor has {list(HIDDEN)}")
    sim = sim_config_from(meta["config"])
    sim = replace(sim, num_envs=cfg.num_envs, seed=cfg.seed, nthread=min(2, torch_threads),
                  rewards=replace(sim.rewards, termination=cfg.termination, low_height=cfg.low_height))
    # the fine-tune's settings that are None keep the student's own
    given = {"min_height": cfg.min_height, "height_floor": cfg.height_floor, "privileged_critic": cfg.privileged_critic}
    sim = replace(sim, **{k: v for k, v in given.items() if v is not None})
    if cfg.family_boost is not None:  # refused before any simulation: the distribution is the student's
        try:
            family_weights(sim.distribution, sim.paper_share, cfg.family_boost)
        except ValueError as exc:
            raise UsageError(f"{student}: {exc}") from None
        sim = replace(sim, family_boost=tuple((f, float(x)) for f, x in cfg.family_boost))
    if cfg.friction_power is not None:
        sim = replace(sim, randomization=replace(sim.randomization, friction_power=cfg.friction_power))
    source = Path(labels_from) if labels_from is not None else student
    obs, act = labels if labels is not None else load_labels(source)
    if obs.shape[1] != sim.obs.dim:
        raise UsageError(f"{source}: its labels have {obs.shape[1]} inputs, the student {sim.obs.dim}")

    pool = {}
    if cfg.mine_share:  # the starting student's, so a resumed run gets the same pool
        pool = mining.screen(student / "policy.pt", sim, cfg.mine_draws, seed=cfg.seed, pool=cfg.mine_pool)
        say(f"hard draws: {mining.said(pool, cfg.mine_draws, cfg.mine_pool)}")

    def prepare(runner, done: int, resumed: bool):
        if not resumed:
            runner.alg.actor.mlp.load_state_dict({k: torch.as_tensor(v) for k, v in saved["mlp"].items()})
        CloningTerm(obs, act, cfg, done).attach(runner.alg)
        if pool:
            runner.env.env.mix_in(pool, cfg.mine_share)
        got = {"student": str(student), "labels": int(len(obs)), "finetune": asdict(cfg)}
        got |= {"mined": {f: len(ts) for f, ts in pool.items()}} if cfg.mine_share else {}
        return got | ({"labels_from": str(source)} if labels_from is not None else {})

    say(f"fine-tuning {student} with PPO + cloning on {len(obs):,} labels: {cfg.iterations} iterations x "
        f"{cfg.num_envs} robots, critic warm-up {cfg.critic_warmup}"
        + (f", fall penalty {cfg.termination:g} x dt" if cfg.termination else "")
        + (f", falls below {cfg.min_height:g} m" if cfg.min_height is not None else "")
        + (f", low-trunk penalty {cfg.low_height:g} x dt below {sim.height_floor:g} m" if cfg.low_height else "")
        + (", privileged critic" if sim.privileged_critic else "")
        + (f", family boost {', '.join(f'{f}={x:g}' for f, x in sim.family_boost) or 'none'}"
           if cfg.family_boost is not None else ""))
    return train(Path(out), cfg.num_envs, cfg.iterations, resume=resume, torch_threads=torch_threads, sim=sim,
                 say=say, max_minutes=max_minutes, ppo=cfg.ppo(), prepare=prepare, checkpoint_every=10)
