"""Simulation and training configuration (frozen; overrides make a copy with dataclasses.replace)."""

from __future__ import annotations

from dataclasses import dataclass

# legged_gym's A1 default pose (SayTap inherits it), Menagerie order FR, FL, RR, RL x (hip, thigh, calf).
DEFAULT_POSE = (-0.1, 0.8, -1.5, 0.1, 0.8, -1.5, -0.1, 1.0, -1.5, 0.1, 1.0, -1.5)


@dataclass(frozen=True)
class SimConfig:
    """The batched A1 environment (paper Sec. 3.2 and App. B-D).

    Attributes:
        substeps: physics steps of 0.005 s per 50 Hz control step.
        action_scale: joint target = default pose + action_scale * action.
        kp, kd: base PD gains (App. C.1); ``kp_range``/``kd_range`` are added when randomising (App. D).
        gain_buckets: randomised gains are drawn from this many distinct (kp, kd) models per axis,
            so robots share MjModel copies (rollout takes one model per robot; a copy each is wasteful).
        noise_level: the App. D table's ranges are multiplied by this to give observation noise
            (the table reads as legged_gym noise scales; 0.05 gives its magnitudes for gravity and joints).
        yaw_weight: w2 of r2 = exp(-4 wz^2). Printed as -0.5 in the paper, almost surely a sign typo:
            legged_gym's analogous term has +0.5 and a negative weight would reward spinning. We use +0.5.
        only_positive_rewards: legged_gym's clipping of the summed step reward at 0 (helps early survival).
        min_height: episodes end when the trunk is below this (App. C.3: 0.25 m).
        episode_steps: time-out (20 s, legged_gym's episode length).
        resample_steps: a new gait and velocity every 150 steps (App. C.2).
        contact_threshold: a foot touches the floor when its touch sensor reads above this (N).
        joint_damping: passive damping per joint type (hip, thigh, calf); see mjcf.py.
        model_source: ``builtin`` or ``menagerie`` (needs ``MENAGERIE_ROOT``; see model.py).
    """

    num_envs: int = 64
    substeps: int = 4
    action_scale: float = 0.25
    kp: float = 20.0
    kd: float = 0.5
    randomize: bool = True
    kp_range: tuple[float, float] = (-5.0, 0.0)
    kd_range: tuple[float, float] = (0.0, 0.25)
    gain_buckets: int = 4
    noise_level: float = 0.05
    yaw_weight: float = 0.5
    only_positive_rewards: bool = True
    min_height: float = 0.25
    episode_steps: int = 1000
    resample_steps: int = 150
    contact_threshold: float = 1.0
    collision_threshold: float = 0.1
    init_height: float = 0.32
    joint_damping: tuple[float, float, float] = (0.0, 0.0, 0.0)
    model_source: str = "builtin"
    nthread: int = 2
    seed: int = 0


def default_config() -> SimConfig:
    return SimConfig()


def eval_config(num_envs: int = 1, seed: int = 0) -> SimConfig:
    """Deterministic evaluation: no gain randomisation, no observation noise."""
    return SimConfig(num_envs=num_envs, randomize=False, noise_level=0.0, seed=seed, episode_steps=10**9,
                     resample_steps=10**9)
