"""Run templates closed-loop with a controller and measure what it realizes (paper Sec. 4.2, Fig. 6).

Metrics per rollout: contact agreement (share of control steps where the realized contact equals
the desired one) overall and per foot, mean forward velocity after the first second and its error
against the command, whether the robot fell, and a status (``ok``, ``fell``, ``unstable``).
A rollout stops being measured at its first fall or non-finite state.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..constants import CONTROL_HZ, MENAGERIE_TO_SAYTAP, SAYTAP_FOOT_ORDER
from ..template import Template
from .config import eval_config
from .policy import Policy

TO_SAYTAP = list(MENAGERIE_TO_SAYTAP)  # realized/desired contacts leave the simulator here
SETTLE_S = 1.0


@dataclass
class SimResult:
    """One closed-loop rollout. Time series are in SayTap foot order."""

    status: str
    fell: bool
    contact_agreement: float
    contact_agreement_per_foot: dict[str, float]
    mean_vx: float | None
    vx_error: float | None
    command_vx: float
    steps: int
    vx: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    desired: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((4, 0)))
    realized: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((4, 0)))

    def as_dict(self) -> dict:
        return {"status": self.status, "fell": self.fell, "contact_agreement": self.contact_agreement,
                "contact_agreement_per_foot": self.contact_agreement_per_foot, "mean_vx": self.mean_vx,
                "vx_error": self.vx_error, "command_vx": self.command_vx, "steps": self.steps}


def simulate(templates: list[Template], policy: Policy, seconds: float = 10.0, seed: int = 0,
             model_source: str = "builtin") -> list[SimResult]:
    """Roll out every template at once (one robot each) for ``seconds``; never raises on a bad template."""
    from .env import A1Env

    n, steps = len(templates), int(round(seconds * CONTROL_HZ))
    cfg = replace(eval_config(num_envs=n, seed=seed), model_source=model_source)
    env = A1Env(cfg, fixed_templates=list(templates))
    alive = np.ones(n, dtype=bool)
    status = np.array(["ok"] * n, dtype=object)
    vx = np.full((n, steps), np.nan)
    desired = np.zeros((n, 4, steps), dtype=np.uint8)
    realized = np.zeros((n, 4, steps), dtype=np.uint8)
    last = np.zeros(n, dtype=int)
    obs, _ = env.observe()
    for k in range(steps):
        with np.errstate(all="ignore"):
            act = policy.act(obs)
        act = np.where(np.isfinite(act), act, 0.0)
        obs, _, _, _, info = env.step(act)
        live = alive.copy()
        vx[live, k] = info["v_base"][live, 0]
        desired[live, :, k] = info["desired"][live][:, TO_SAYTAP]
        realized[live, :, k] = info["contact"][live][:, TO_SAYTAP]
        last[live] = k + 1
        status[live & info["unstable"]] = "unstable"
        status[live & info["fell"] & ~info["unstable"]] = "fell"
        alive &= ~info["fell"]
        if not alive.any():
            break
    out = []
    settle = int(SETTLE_S * CONTROL_HZ)
    for i, t in enumerate(templates):
        m = last[i]
        agree = (desired[i, :, :m] == realized[i, :, :m]) if m else np.zeros((4, 1), dtype=bool)
        per_foot = {f: round(float(agree[j].mean()), 4) for j, f in enumerate(SAYTAP_FOOT_ORDER)}
        tail = vx[i, settle:m]
        mean_vx = float(np.nanmean(tail)) if tail.size and np.isfinite(tail).any() else None
        out.append(SimResult(status=str(status[i]), fell=status[i] != "ok", contact_agreement=round(float(agree.mean()), 4),
                             contact_agreement_per_foot=per_foot, mean_vx=None if mean_vx is None else round(mean_vx, 4),
                             vx_error=None if mean_vx is None else round(abs(mean_vx - t.velocity), 4),
                             command_vx=t.velocity, steps=int(m), vx=vx[i, :m], desired=desired[i, :, :m],
                             realized=realized[i, :, :m]))
    return out


def plot(result: SimResult, path, title: str = "") -> None:
    """The paper's Figure 6 view: forward velocity, desired pattern and realized pattern over time."""
    from ..report.figures import sim_view

    title = title or f"contact agreement {result.contact_agreement:.2f}, status {result.status}"
    sim_view((result.vx, result.desired, result.realized), result.command_vx, path, title)
