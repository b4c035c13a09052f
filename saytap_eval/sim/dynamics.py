"""Dynamics presets (robustness checks) and dynamics randomization (training), on MjModel copies.

A :class:`Dynamics` describes one physical variant of the A1: passive joint damping, ground
friction, trunk payload and centre-of-mass shift, motor strength, servo gains, horizontal pushes
and actuation latency. ``apply`` writes the model-side fields into an MjModel (a copy: ``A1Env``
shares models between robots); pushes and latency are applied by the environment while stepping.

Presets (``--dynamics NAME``; sources in ``../shared/reference/robustness-and-gait-parameters.md``):

- ``nominal``: the toolkit's model as trained (SimConfig defaults).
- ``damped``: passive joint damping 1 N m s/rad (hip abduction), 2 (thigh, calf): Menagerie's A1.
- ``slippery``: ground friction 0.4 on every contact (the low end of Playground's Go1 range).
- ``payload``: +2 kg on the trunk (inside walk-these-ways' and RoboGauge's -1..+3 kg).
- ``push``: horizontal velocity kicks of 0.5-1.0 m/s every 2-3 s, seeded (legged_gym's magnitude,
  Playground's interval).
- ``menagerie``: Menagerie's own A1 (``MENAGERIE_ROOT``), adapted to the toolkit's sensors and servos.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.registry import Registry

TRUNK = "trunk"


@dataclass(frozen=True)
class Dynamics:
    """One physical variant of the robot.

    Attributes:
        name, description, source: what it is and where its numbers come from.
        joint_damping: passive damping (hip abduction, thigh, calf) in N m s/rad; None keeps the model's.
        friction: sliding friction of every geom (MuJoCo takes the max of a contact pair); None keeps it.
        payload_kg: mass added to the trunk.
        com_shift: shift of the trunk's centre of mass (m, trunk frame).
        motor_strength: scales servo torque (gain, bias and torque limit together).
        push: (min, max) horizontal speed of a kick in m/s, or None for no pushes.
        push_interval_s: (min, max) seconds between kicks.
        latency_substeps: physics substeps (0.005 s each) during which the previous target is still held.
        model_source: ``builtin`` or ``menagerie``.
    """

    name: str
    description: str = ""
    source: str = ""
    joint_damping: tuple[float, float, float] | None = None
    friction: float | None = None
    payload_kg: float = 0.0
    com_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)
    motor_strength: float = 1.0
    push: tuple[float, float] | None = None
    push_interval_s: tuple[float, float] = (2.0, 3.0)
    latency_substeps: int = 0
    model_source: str = "builtin"


NOMINAL = "nominal"
"""The name of the toolkit's own model as trained (the default everywhere a preset is chosen)."""

REGISTRY: Registry[Dynamics] = Registry("dynamics preset")
for _p in (
    Dynamics(NOMINAL, "the toolkit's A1 as trained", "saytap_eval/sim/mjcf.py"),
    Dynamics("damped", "passive joint damping 1 (hip abduction) / 2 (thigh, calf) N m s/rad",
             "MuJoCo Menagerie unitree_a1", joint_damping=(1.0, 2.0, 2.0)),
    Dynamics("slippery", "ground friction 0.4", "MuJoCo Playground Go1 joystick: floor friction U(0.4, 1.0)",
             friction=0.4),
    Dynamics("payload", "+2 kg on the trunk", "walk-these-ways rand_regular / RoboGauge: -1 to +3 kg",
             payload_kg=2.0),
    Dynamics("push", "horizontal velocity kicks of 0.5-1.0 m/s every 2-3 s",
             "legged_gym (max 1 m/s), MuJoCo Playground (every 1-3 s)", push=(0.5, 1.0), push_interval_s=(2.0, 3.0)),
    Dynamics("menagerie", "MuJoCo Menagerie's own A1 ($MENAGERIE_ROOT), adapted to the toolkit's sensors and servos",
             "MuJoCo Menagerie unitree_a1", model_source="menagerie"),
):
    REGISTRY.register(_p.name, _p)


def preset_names() -> list[str]:
    return REGISTRY.names()


def get_preset(name: str) -> Dynamics:
    """The preset called ``name``; a KeyError lists the known names."""
    return REGISTRY.get(name)


def resolve(dynamics: str | Dynamics | None) -> Dynamics:
    """A preset name or a preset -> the preset; None is the nominal model. The one place a name
    becomes a preset, so the simulator only ever sees :class:`Dynamics` objects."""
    if dynamics is None:
        return get_preset(NOMINAL)
    return get_preset(dynamics) if isinstance(dynamics, str) else dynamics


def dynamics_listing() -> str:
    lines = []
    for name in preset_names():
        p = get_preset(name)
        lines.append(f"{name:<10} {p.description}")
        lines.append(f"{'':<10} source: {p.source}")
    return "\n".join(lines)


def check_dynamics(name: str) -> Dynamics:
    """The preset called ``name`` (exit 2 with the known names otherwise), checked before any work."""
    try:
        preset = get_preset(name)
    except KeyError as exc:
        raise UsageError(str(exc)) from None
    if preset.model_source == "menagerie":
        # fail before minutes of sampling or simulating, not after
        root = os.environ.get("MENAGERIE_ROOT")
        if not root or not (Path(root) / "unitree_a1" / "scene.xml").is_file():
            where = f"; {root}/unitree_a1/scene.xml does not exist" if root else ""
            raise UsageError(f"--dynamics {name} needs MENAGERIE_ROOT pointing at a folder with unitree_a1/ "
                             f"(a clone of github.com/google-deepmind/mujoco_menagerie){where}")
    return preset


def set_gains(m, kp: float, kd: float, strength: float = 1.0, torque_limit: float | None = None):
    """Position servos: torque = strength * (kp (target - q) - kd qdot), clipped at strength * limit."""
    m.actuator_gainprm[:, 0] = strength * kp
    m.actuator_biasprm[:, 1] = -strength * kp
    m.actuator_biasprm[:, 2] = -strength * kd
    if torque_limit is not None:
        m.actuator_forcerange[:, 0] = -strength * torque_limit
        m.actuator_forcerange[:, 1] = strength * torque_limit
    return m


def apply(m, dyn: Dynamics, kp: float, kd: float, torque_limit: float):
    """Write ``dyn``'s model-side fields into MjModel ``m`` (in place; pass a copy) and return it.

    The 12 leg joints are the dofs after the free joint, three per leg (abduction, thigh, calf).
    """
    if dyn.joint_damping is not None:
        m.dof_damping[6:] = np.tile(np.asarray(dyn.joint_damping, dtype=float), 4)
    if dyn.friction is not None:
        m.geom_friction[:, 0] = dyn.friction
    trunk = m.body(TRUNK).id
    if dyn.payload_kg:
        base = float(m.body_mass[trunk])
        m.body_mass[trunk] = base + dyn.payload_kg
        m.body_inertia[trunk] *= (base + dyn.payload_kg) / base  # same shape, heavier
    if any(dyn.com_shift):
        m.body_ipos[trunk] += np.asarray(dyn.com_shift, dtype=float)
    return set_gains(m, kp, kd, dyn.motor_strength, torque_limit)


MAX_FRICTION_POWER = 10.0
"""The largest ``Randomization.friction_power`` (10: six floors in ten within 1% of the range's low end)."""


@dataclass(frozen=True)
class Randomization:
    """Training-time ranges (issue 9): each robot draws one model from a bank of ``bank`` variants.

    Defaults cover every preset above: damping 0-2.5 N m s/rad (hip abduction gets half, as in
    Menagerie), friction 0.3-1.25, payload -1..+3 kg, CoM +-5 cm, motor strength +-10%, pushes of up
    to 1 m/s every 4-8 s, and up to one control step (4 substeps) of latency.

    Damping is drawn as lo + (hi - lo) * u ** damping_power: with kp 20 servos, Menagerie's 2 N m s/rad
    nearly stalls a fast swing, and a first run that drew it uniformly (mean 1.25) lost the paper
    controller's gaits within 350 iterations (wide-suite agreement 0.83 -> 0.81, pace 0.86 -> 0.76)
    instead of learning the damped ones; power 2 keeps the whole range with a median of 0.6.

    Friction is drawn likewise with ``friction_power`` (1, the default: uniform, as every run before
    2026-12-24 drew it, the same numbers from the same seed): power 2 puts a third of the randomized
    models at or below the ``slippery`` preset's 0.4, against a tenth. Measured 2026-12-24 (students
    ``-dfp4-ft``, bench/RESULTS.md): their slippery runs stayed level (about a quarter fall).
    """

    bank: int = 48
    damping: tuple[float, float] = (0.0, 2.5)
    damping_power: float = 2.0
    friction: tuple[float, float] = (0.3, 1.25)
    friction_power: float = 1.0
    payload_kg: tuple[float, float] = (-1.0, 3.0)
    com_shift_m: float = 0.05
    motor_strength: tuple[float, float] = (0.9, 1.1)
    push: tuple[float, float] = (0.0, 1.0)
    push_interval_s: tuple[float, float] = (4.0, 8.0)
    max_latency_substeps: int = 4
    nominal_share: float = 0.3

    def __post_init__(self):
        """Refuse a bank that cannot be drawn: a wrong-way or negative range, a power that is not
        positive (friction's at most ``MAX_FRICTION_POWER``), a share outside [0, 1]: the CLI's
        checks, here for every caller (Python, a stored config)."""
        if isinstance(self.bank, bool) or int(self.bank) != self.bank or self.bank < 1:
            raise ValueError(f"bank is a number of models, at least 1, got {self.bank!r}")
        for name, floor, open_floor in (("damping", 0.0, False), ("friction", 0.0, True), ("payload_kg", None, False),
                                        ("motor_strength", 0.0, True), ("push", 0.0, False),
                                        ("push_interval_s", 0.0, True)):
            lo, hi = (float(v) for v in getattr(self, name))
            low_ok = floor is None or (lo > floor if open_floor else lo >= floor)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi and low_ok):
                need = "" if floor is None else f", low {'>' if open_floor else '>='} {floor:g}"
                raise ValueError(f"{name} is a range (low, high) with low <= high{need}, got {getattr(self, name)!r}")
        if not self.damping_power > 0:
            raise ValueError(f"damping_power must be positive, got {self.damping_power!r}")
        if not 0 < self.friction_power <= MAX_FRICTION_POWER:
            raise ValueError(f"friction_power must be positive and at most {MAX_FRICTION_POWER:g}, "
                             f"got {self.friction_power!r}")
        if not 0 <= self.com_shift_m < 1:
            raise ValueError(f"com_shift_m is a shift in [0, 1) m, got {self.com_shift_m!r}")
        if int(self.max_latency_substeps) != self.max_latency_substeps or self.max_latency_substeps < 0:
            raise ValueError(f"max_latency_substeps is a whole number of substeps >= 0, got {self.max_latency_substeps!r}")
        if not 0 <= self.nominal_share <= 1:
            raise ValueError(f"nominal_share is a share in [0, 1], got {self.nominal_share!r}")

    def ranges(self) -> np.ndarray:
        """(8, 2): the (low, high) each of ``PARAMETERS`` is drawn from (damping: the thigh's and calf's)."""
        c = self.com_shift_m
        return np.array([self.damping, self.friction, self.payload_kg, (-c, c), (-c, c), (-c, c),
                         self.motor_strength, (0, self.max_latency_substeps)], dtype=float)

    def scale(self, values: np.ndarray) -> np.ndarray:
        """``PARAMETERS`` values (..., 8) mapped so that each one's range above becomes [-1, 1].

        The privileged critic's input (privileged.py): raw, the latency (0-4) would outweigh the CoM
        shift (+-0.05) by a factor of 80 at the critic's first layer. Values outside a range (a preset's,
        or the nominal model's friction) map a little outside [-1, 1]; an empty range maps to 0.
        """
        lo, hi = self.ranges().T
        half = (hi - lo) / 2
        return (np.asarray(values, dtype=float) - (lo + hi) / 2) / np.where(half > 0, half, 1.0)


PARAMETERS = ("damping", "friction", "payload_kg", "com_x", "com_y", "com_z", "motor_strength", "latency_substeps")
"""The per-robot quantities ``draw`` randomizes, in the order ``parameters`` and ``Randomization.ranges`` give them."""


def parameters(dyn: Dynamics, model) -> np.ndarray:
    """(8,) ``dyn``'s values of ``PARAMETERS`` on the unmodified ``model`` (what ``apply`` would make of it).

    A field the variant leaves alone reads the model's own: damping is a thigh's (dof 7: the free
    joint's 6, then abduction), friction the largest geom's, which is what a foot on the floor gets
    (MuJoCo takes a contact pair's maximum; ``apply`` sets every geom alike).
    """
    damping = dyn.joint_damping[1] if dyn.joint_damping is not None else float(model.dof_damping[7])
    friction = dyn.friction if dyn.friction is not None else float(model.geom_friction[:, 0].max())
    return np.array([damping, friction, dyn.payload_kg, *dyn.com_shift, dyn.motor_strength, dyn.latency_substeps],
                    dtype=float)


def _powered(rng: np.random.Generator, bounds: tuple[float, float], power: float) -> float:
    """lo + (hi - lo) * u ** power for one uniform u: with power 1, bit for bit numpy's
    ``rng.uniform(lo, hi)`` (which computes lo + (hi - lo) * u), so banks drawn before a power existed stay the same."""
    lo, hi = bounds
    return float(lo + (hi - lo) * rng.uniform() ** power)


def draw(rng: np.random.Generator, r: Randomization) -> Dynamics:
    """One random variant of the physics; the caller draws the servo gains (App. D ranges)."""
    d = _powered(rng, r.damping, r.damping_power)
    return Dynamics(
        name="random", joint_damping=(0.5 * d, d, d), friction=_powered(rng, r.friction, r.friction_power),
        payload_kg=float(rng.uniform(*r.payload_kg)),
        com_shift=tuple(float(x) for x in rng.uniform(-r.com_shift_m, r.com_shift_m, 3)),
        motor_strength=float(rng.uniform(*r.motor_strength)), push=r.push, push_interval_s=r.push_interval_s,
        latency_substeps=int(rng.integers(0, r.max_latency_substeps + 1)))


@dataclass
class Pushes:
    """Per-robot push timers: every interval, a random horizontal velocity kick (added to the base's
    world-frame linear velocity). Each robot has its own generator so evaluation is seeded per template."""

    interval_s: tuple[float, float]
    speed: tuple[float, float]
    dt: float
    rngs: list = field(default_factory=list)
    timers: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def reset(self, idx: np.ndarray, rngs: list) -> None:
        if len(self.timers) < max(idx, default=-1) + 1:
            self.timers = np.resize(self.timers, max(idx) + 1)
            self.rngs += [None] * (len(self.timers) - len(self.rngs))
        for i, g in zip(idx, rngs):
            self.rngs[int(i)] = g
            self.timers[int(i)] = g.uniform(*self.interval_s)

    def kicks(self, enabled: np.ndarray) -> np.ndarray:
        """(N, 2) velocity kicks for this control step (zeros for robots not due or not enabled)."""
        self.timers = self.timers - self.dt
        out = np.zeros((len(self.timers), 2))
        for i in np.flatnonzero((self.timers <= 0) & enabled):
            g = self.rngs[i]
            angle, speed = g.uniform(0, 2 * np.pi), g.uniform(*self.speed)
            out[i] = speed * np.cos(angle), speed * np.sin(angle)
            self.timers[i] = g.uniform(*self.interval_s)
        return out

