"""The controller's observation layout and its options (issue 9, item 3): look-ahead, phase input, privileged critic.

``ObsOptions()`` is the paper's observation (Sec. 3.2, App. C; ``a1.OBS_LAYOUT``): 45 proprioceptive
and command values, then the desired contacts of the next L_w = 5 steps (4 feet each, step-major).
Two options, both for ablations and both off by default:

- ``look_ahead`` L: the window covers steps t+1..t+L instead of t+1..t+5 (a longer view of the
  template helps anticipate slow gaits; the paper fixes L_w = 5).
- ``phase_input``: sin and cos of 2 pi (t mod T) / T appended after the window, the template's
  cycle position (a clock many gait controllers get; SayTap's controller must infer it).

Width = 45 + 4 L (+ 2 with the phase); the critic adds the base linear velocity (3). Because
45 + 4 L is odd and the phase adds 2, every width belongs to exactly one (L, phase) pair, so
``from_width`` recovers the options from a network's input layer.

A third option serves students that must infer what they cannot see (issue 20: a friction, a
velocity): ``obs_history`` H appends the proprioceptive values (``PROPRIO``: angular velocity,
gravity, joint positions and velocities, last action; 42 values, the command left out as it is
constant) of the H previous control steps, most recent first, as the robot observed them (noisy).
A fresh episode repeats its first values. Widths with a history are no longer unique, so a network
with one states it in its ``meta["config"]`` and ``from_width`` assumes none.

A fourth option changes only the critic (training), never the actor:

- ``privileged_critic``: the critic also gets ``PRIVILEGED`` (16 values, privileged.py): its robot's
  dynamics parameters, realized foot contacts and foot heights (an asymmetric actor-critic, as in
  walk-these-ways and MuJoCo Playground's ``privileged_state``). Its critic width can equal another
  layout's plain one, so a checkpoint's options come from both widths (``widen.checkpoint_obs``).
"""

from __future__ import annotations

from dataclasses import dataclass, is_dataclass, replace

import numpy as np

from saytap_eval.language.constants import WINDOW
from saytap_eval.sim.a1 import OBS_DIM, OBS_LAYOUT
from saytap_eval.sim.dynamics import PARAMETERS

BASE_DIM = OBS_LAYOUT["desired_contacts"][0]  # everything before the contact window (45)
MAX_LOOK_AHEAD = 25
MAX_HISTORY = 8
PROPRIO = (*range(0, 6), *range(9, BASE_DIM))  # the base values a history frame repeats (not the command)
CRITIC_EXTRA = 3  # the critic's privileged base linear velocity, after the actor's values
# the privileged critic's further columns, after the linear velocity (computed in privileged.py)
PRIVILEGED = (*(f"dyn.{p}" for p in PARAMETERS), *(f"foot_contact[{f}]" for f in range(4)),
              *(f"foot_height[{f}]" for f in range(4)))
# their names in SimConfig and a policy's meta["config"]
FIELDS = ("look_ahead", "phase_input", "privileged_critic", "obs_history")


@dataclass(frozen=True)
class ObsOptions:
    """The observation options of one controller (defaults: the paper's 65-value observation).

    Attributes:
        look_ahead: steps of desired contacts in the window (paper: L_w = 5), 1..MAX_LOOK_AHEAD.
        phase_input: append sin and cos of the template's cycle position.
        privileged_critic: the critic also sees ``PRIVILEGED``; the actor's input is the same either way.
        obs_history: previous control steps whose ``PROPRIO`` values follow (0: none, the paper's).
    """

    look_ahead: int = WINDOW
    phase_input: bool = False
    privileged_critic: bool = False
    obs_history: int = 0

    def __post_init__(self):
        la = self.look_ahead
        if isinstance(la, (bool, np.bool_)) or not isinstance(la, (int, np.integer)) or not 1 <= la <= MAX_LOOK_AHEAD:
            raise ValueError(f"look_ahead must be a whole number in 1..{MAX_LOOK_AHEAD}, got {la!r}")
        if not isinstance(self.phase_input, (bool, np.bool_)):
            raise ValueError(f"phase_input must be true or false, got {self.phase_input!r}")
        if not isinstance(self.privileged_critic, (bool, np.bool_)):
            raise ValueError(f"privileged_critic must be true or false, got {self.privileged_critic!r}")
        h = self.obs_history
        if isinstance(h, (bool, np.bool_)) or not isinstance(h, (int, np.integer)) or not 0 <= h <= MAX_HISTORY:
            raise ValueError(f"obs_history must be a whole number in 0..{MAX_HISTORY}, got {h!r}")
        object.__setattr__(self, "obs_history", int(h))
        object.__setattr__(self, "look_ahead", int(la))
        object.__setattr__(self, "phase_input", bool(self.phase_input))
        object.__setattr__(self, "privileged_critic", bool(self.privileged_critic))

    @property
    def dim(self) -> int:
        """The actor's observation width."""
        return BASE_DIM + 4 * self.look_ahead + (2 if self.phase_input else 0) + len(PROPRIO) * self.obs_history

    @property
    def critic_dim(self) -> int:
        return self.dim + CRITIC_EXTRA + (len(PRIVILEGED) if self.privileged_critic else 0)

    @property
    def actor(self) -> ObsOptions:
        """These options without the critic's: what a policy's weights take (``Policy.obs``)."""
        return replace(self, privileged_critic=False)

    @property
    def is_paper(self) -> bool:
        return self == PAPER

    def as_dict(self) -> dict:
        """The options by name; ``privileged_critic`` only when set (older runs and every policy lack it)."""
        return {"look_ahead": self.look_ahead, "phase_input": self.phase_input,
                **({"privileged_critic": True} if self.privileged_critic else {}),
                **({"obs_history": self.obs_history} if self.obs_history else {})}

    def describe(self) -> str:
        return (f"look-ahead {self.look_ahead} steps" + (", phase input" if self.phase_input else "")
                + (f", {self.obs_history} steps of history" if self.obs_history else "")
                + (", privileged critic" if self.privileged_critic else ""))

    def layout(self) -> dict[str, tuple[int, int]]:
        """name -> (start, size) of the actor observation, as ``a1.OBS_LAYOUT`` for the paper's."""
        out = {k: v for k, v in OBS_LAYOUT.items() if k != "desired_contacts"}
        out["desired_contacts"] = (BASE_DIM, 4 * self.look_ahead)
        if self.phase_input:
            out["phase"] = (BASE_DIM + 4 * self.look_ahead, 2)
        if self.obs_history:
            out["history"] = (self.dim - len(PROPRIO) * self.obs_history, len(PROPRIO) * self.obs_history)
        return out

    def names(self, critic: bool = False) -> list[str]:
        """One name per observation entry; equal names mean the same quantity across options."""
        names = []
        for key, (_, n) in self.layout().items():
            if key == "desired_contacts":
                names += [f"contact[t+{k + 1}][{f}]" for k in range(self.look_ahead) for f in range(4)]
            elif key == "phase":
                names += ["phase_sin", "phase_cos"]
            elif key == "history":  # the base values' names are the first BASE_DIM already listed
                names += [f"{names[j]}@t-{k + 1}" for k in range(self.obs_history) for j in PROPRIO]
            else:
                names += [f"{key}[{i}]" for i in range(n)]
        if not critic:
            return names
        return names + [f"lin_vel[{i}]" for i in range(CRITIC_EXTRA)] + (list(PRIVILEGED) if self.privileged_critic else [])

    @classmethod
    def from_width(cls, width: int, critic: bool = False, privileged_critic: bool = False) -> ObsOptions:
        """The options whose actor (or critic, privileged or not) observation has this width; ValueError if none has.

        An actor's width says nothing of the critic: the options returned for it have ``privileged_critic`` False.
        Nor does it say whether there is a history (``obs_history``): the options returned have none.
        """
        privileged = critic and privileged_critic
        rest = int(width) - BASE_DIM - (CRITIC_EXTRA if critic else 0) - (len(PRIVILEGED) if privileged else 0)
        phase = rest % 4 == 2
        la = (rest - (2 if phase else 0)) // 4
        if rest <= 0 or rest % 2 or not 1 <= la <= MAX_LOOK_AHEAD:
            raise ValueError(f"no {'privileged ' if privileged else ''}observation layout is {width} values wide")
        return cls(la, phase, privileged)

    @classmethod
    def from_config(cls, config) -> ObsOptions:
        """The options stated in a ``SimConfig`` or its ``asdict`` (a policy's ``meta["config"]``).

        Fields that are absent mean the paper's values: controllers trained before the options existed
        carry no such fields and used the paper's observation. A policy's own input is ``.actor`` of these.
        """
        if config is None:
            return cls()
        if is_dataclass(config):
            config = {k: getattr(config, k) for k in FIELDS if hasattr(config, k)}
        if not isinstance(config, dict):
            raise TypeError(f"expected a config dict, found {type(config).__name__}")
        return cls(**{k: config[k] for k in FIELDS if k in config})


PAPER = ObsOptions()
"""The paper's observation (L_w = 5, no phase): 65 values, ``a1.OBS_LAYOUT``."""
assert PAPER.dim == OBS_DIM and PAPER.layout() == OBS_LAYOUT


def column_map(src: ObsOptions, dst: ObsOptions, critic: bool = False) -> np.ndarray:
    """For each entry of ``dst``'s observation, its index in ``src``'s, or -1 where ``src`` has none."""
    where = {n: i for i, n in enumerate(src.names(critic))}
    return np.array([where.get(n, -1) for n in dst.names(critic)])
