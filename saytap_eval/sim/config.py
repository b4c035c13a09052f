"""Simulation and training configuration (frozen; overrides make a copy with dataclasses.replace)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from saytap_eval.language.constants import WINDOW
from saytap_eval.sim.a1 import DEFAULT_POSE  # noqa: F401  (re-exported: the pose is an A1 fact, see a1.py)
from saytap_eval.sim.dynamics import Randomization
from saytap_eval.sim.obs import ObsOptions

MACHINE_FIELDS = ("num_envs", "nthread")  # how a run is spread over the machine, not what it trains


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
        only_positive_rewards: legged_gym's clipping of the summed step reward at 0 (helps early survival).
        min_height: episodes end when the trunk is below this (App. C.3: 0.25 m).
        episode_steps: time-out (20 s, legged_gym's episode length).
        resample_steps: a new gait and velocity every 150 steps (App. C.2).
        contact_threshold: a foot touches the floor when its touch sensor reads above this (N).
        joint_damping: passive damping per joint type (hip, thigh, calf); see mjcf.py.
        model_source: ``builtin`` or ``menagerie`` (needs ``MENAGERIE_ROOT``; see model.py).
        distribution: training patterns, ``paper`` (App. A) or ``wide`` (issue 9; see wide.py).
        dynamics_randomization: draw each robot's model from ``randomization``'s bank (damping, friction,
            payload, CoM, motor strength, pushes, latency; see dynamics.py) instead of gain buckets only.
        look_ahead: steps of desired contacts the controller sees (the paper's L_w = 5, Sec. 3); an
            ablation option of issue 9 (see obs.py), like ``phase_input``.
        phase_input: append sin and cos of the template's cycle position to the observation (obs.py).
        obs_history: previous control steps of proprioception appended to the actor's observation
            (obs.py; not the paper's: issue 20's students, which must infer what they cannot see).
        privileged_critic: not the paper's (issue 9): the critic, used only in training, also sees each
            robot's dynamics parameters, realized foot contacts and foot heights (privileged.py); the
            actor, and so the exported policy, is unchanged. Off by default.
        clearance_height: the swing-foot height (m, sole above the floor) that the optional
            ``rewards.foot_clearance`` term pays for in full; unused while its scale is 0.
        height_floor: the trunk height (m) below which the optional ``rewards.low_height`` term
            penalises (the reference plans its trunk at 0.28 m); above ``min_height``; unused while
            its scale is 0.
        paper_share: with the ``wide`` distribution, the share of draws taken by its ``PAPER`` family
            (the paper's own generator, App. A); None gives every family an equal share (1/10). Not the
            paper's (issue 9): the prompts' examples and the templates models write follow App. A's
            conventions (a pace's right pair at the end of the cycle, not half a cycle later).
        family_boost: (family, factor) pairs that multiply those families' target shares (then
            renormalized; ``patterns.family_weights``): more of the draws for the family a student
            walks worst (issue 20's DAgger rounds). Not the paper's; empty (no boost) by default.
            Checked where it is used (``family_weights``: the environment, ``DistillConfig``), as
            the family names live above this module.
        rewards: the reward scales (App. B).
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
    distribution: str = "paper"
    dynamics_randomization: bool = False
    look_ahead: int = WINDOW
    phase_input: bool = False
    privileged_critic: bool = False
    obs_history: int = 0
    clearance_height: float = 0.08
    height_floor: float = 0.28
    paper_share: float | None = None
    family_boost: tuple[tuple[str, float], ...] = ()
    randomization: Randomization = field(default_factory=Randomization)
    rewards: RewardScales = field(default_factory=lambda: RewardScales())

    def __post_init__(self):
        self.obs  # noqa: B018  (validates the observation options: ValueError on a bad value)
        if not 0.0 < self.clearance_height <= 0.3:
            raise ValueError(f"clearance_height must be in (0, 0.3] m, got {self.clearance_height!r}")
        if self.rewards.low_height and not self.min_height < self.height_floor <= MAX_HEIGHT_FLOOR:
            raise ValueError(f"height_floor must be in (min_height {self.min_height:g}, {MAX_HEIGHT_FLOOR:g}] m while the "
                             f"low_height term is on, got {self.height_floor!r}")
        if self.paper_share is not None:
            if self.distribution != "wide":
                raise ValueError("paper_share applies to the wide distribution only")
            if not 0.0 < self.paper_share < 1.0:
                raise ValueError(f"paper_share must be in (0, 1), got {self.paper_share!r}")

    @property
    def obs(self) -> ObsOptions:
        """The observation options (obs.py); the defaults are the paper's 65 values."""
        return ObsOptions(self.look_ahead, self.phase_input, self.privileged_critic, self.obs_history)


@dataclass(frozen=True)
class RewardScales:
    """Weights of the 8 reward terms of App. B, as printed except ``yaw_rate``.

    ``yaw_rate`` is w2 of r2 = exp(-4 wz^2). Printed as -0.5 in the paper, almost surely a sign typo:
    legged_gym's analogous term has +0.5 and a negative weight would reward spinning. We use +0.5.

    ``foot_clearance`` is not the paper's: an optional swing-foot height term for the ablations of
    issue 9 (``rewards.foot_clearance``), off (0) by default; the environment skips it while it is 0.

    ``termination`` is not the paper's either: legged_gym's termination term, ``termination`` x dt on
    the step a robot falls, added after the only-positive clip so that the clip cannot cancel it
    (legged_gym's ``compute_reward``); off (0) by default. The paper's clipped rewards make a fall
    cost only the rest of the episode's reward (about 2 at 0.02 a step and gamma 0.99); -100 doubles that.

    ``low_height`` is not the paper's either (issue 20's fine-tunes): ``low_height`` x dt x the trunk's
    shortfall below ``SimConfig.height_floor``, as a share of the margin down to the fall height
    (``rewards.low_height``: 0 at the floor, 1 at ``min_height``), added after the clip like
    ``termination``. The students' replay falls are landings that sink below 0.25 m with no tilt
    before them; the termination penalty arrives on the fall step only, this one on every step of a
    landing that sinks toward it, near-misses included. Off (0) by default.
    """

    lin_vel: float = 1.0
    yaw_rate: float = 0.5
    contact: float = -1.0
    action_rate: float = -0.005
    roll_pitch_rate: float = -0.05
    vertical_vel: float = -2.0
    collision: float = -1.0
    hip: float = -0.03
    foot_clearance: float = 0.0
    termination: float = 0.0
    low_height: float = 0.0


MAX_TERMINATION = 1000.0
"""The largest fall penalty (``RewardScales.termination`` >= -this): 20 a fall at dt 0.02."""

MAX_LOW_HEIGHT = 1000.0
"""The largest low-trunk penalty (``RewardScales.low_height`` >= -this): 20 a step at the fall height."""

MAX_HEIGHT_FLOOR = 0.35
"""The highest ``SimConfig.height_floor`` (m): above the A1's standing trunk (about 0.3 m) every step would pay."""


@dataclass(frozen=True)
class PPOConfig:
    """legged_gym's PPO settings (rsl_rl 5.x names), as SayTap trained with them (App. C)."""

    num_learning_epochs: int = 5
    num_mini_batches: int = 4
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    value_loss_coef: float = 1.0
    entropy_coef: float = 0.01
    learning_rate: float = 1e-3
    max_grad_norm: float = 1.0
    use_clipped_value_loss: bool = True
    schedule: str = "adaptive"
    desired_kl: float = 0.01
    num_steps_per_env: int = 24
    bf16: bool = False
    init_std: float = 1.0
    """The action noise's initial standard deviation (a fine-tune from a good actor starts lower)."""


def _tuples(v):
    return tuple(_tuples(x) for x in v) if isinstance(v, list) else v


def sim_config_from(d: dict) -> SimConfig:
    """The ``SimConfig`` a run's ``meta["config"]`` (``asdict`` of one, through JSON) describes.

    A field the dict lacks is older than its option and takes the default (as ``config_difference``
    reads old runs); a field this version does not know is an error, not silently dropped.
    """
    known = {f.name for f in fields(SimConfig)}
    unknown = sorted(set(d) - known)
    if unknown:
        raise ValueError(f"unknown SimConfig field(s) {', '.join(unknown)}")
    kw = {k: _tuples(v) for k, v in d.items() if k not in ("randomization", "rewards")}
    if "randomization" in d:
        kw["randomization"] = Randomization(**{k: _tuples(v) for k, v in d["randomization"].items()})
    if "rewards" in d:
        kw["rewards"] = RewardScales(**d["rewards"])
    return SimConfig(**kw)


def wide_config() -> SimConfig:
    """Controller v2 (issue 9): the wide pattern distribution with dynamics randomization."""
    return SimConfig(distribution="wide", dynamics_randomization=True)


def default_config() -> SimConfig:
    return SimConfig()


def eval_config(num_envs: int = 1, seed: int = 0) -> SimConfig:
    """Deterministic evaluation: no gain randomisation, no observation noise."""
    return SimConfig(num_envs=num_envs, randomize=False, noise_level=0.0, seed=seed, episode_steps=10**9,
                     resample_steps=10**9)
