"""Run templates closed-loop with a controller and measure what it realizes (paper Sec. 4.2, Fig. 6).

All templates given to ``simulate`` run in one batch (one robot each); a template's numbers do not
depend on its batch (the initial-state noise is seeded per template, see ``A1Env._reset_rngs``).
A robot stops being measured at its first fall or non-finite state; the metrics (``metrics.py``)
still cover the whole requested horizon, counting the cells after a fall as mismatches.
The environment observes what the policy was trained to see (``Policy.obs``: look-ahead and phase
input, obs.py); a policy without the attribute gets the paper's observation.
A policy with an envelope (``controllers/envelope.py``) declines some templates: those robots walk a
stand instead (``walked``), their desired series stays the asked-for template's, so the metrics
measure what standing did with it, and the raw dict's ``declined`` names the cell ("" elsewhere).
"""

from __future__ import annotations

import contextlib
import math
import sys
from dataclasses import dataclass, field, replace

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ, MENAGERIE_TO_SAYTAP, SAYTAP_FOOT_ORDER
from saytap_eval.language.template import Template
from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim import metrics as M
from saytap_eval.sim.config import eval_config
from saytap_eval.sim.controllers.base import Controller, Policy, ReferenceController
from saytap_eval.sim.controllers.envelope import stand_for
from saytap_eval.sim.env import A1Env
from saytap_eval.sim.obs import PAPER
from saytap_eval.sim.record import RawRecorder

TO_SAYTAP = list(MENAGERIE_TO_SAYTAP)  # realized/desired contacts leave the simulator here
SETTLE_S = 1.0
DT = 1.0 / CONTROL_HZ
SETTLE = int(SETTLE_S * CONTROL_HZ)

_FEET = SAYTAP_FOOT_ORDER


@dataclass
class SimResult:
    """One closed-loop rollout. Time series are in SayTap foot order and stop at the fall.

    ``steps`` is the number of measured control steps (up to and including a fall);
    ``horizon_steps`` the number requested. Contact metrics span the whole horizon.
    """

    status: str
    fell: bool
    contact_agreement: float
    contact_agreement_per_foot: dict[str, float]
    mean_vx: float | None
    vx_error: float | None
    command_vx: float
    steps: int
    horizon_steps: int = 0
    fall_time_s: float | None = None
    contact_kappa: float | None = None
    stance_recall: float | None = None
    swing_recall: float | None = None
    stance_recall_per_foot: dict[str, float | None] = field(default_factory=dict)
    swing_recall_per_foot: dict[str, float | None] = field(default_factory=dict)
    chance_agreement: float = 0.0
    declined: str | None = None
    declined_ground: str | None = None
    heading_drift_deg: float | None = None
    lateral_drift_m: float | None = None
    dynamics: str = "nominal"
    vx: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    desired: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((4, 0)))
    realized: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((4, 0)))
    pos: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 3)))
    yaw: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    SERIES = ("vx", "desired", "realized", "pos", "yaw")

    def as_dict(self) -> dict:
        """The scalar results (JSON-ready; undefined values are ``None``)."""
        return {k: v for k, v in self.__dict__.items() if k not in self.SERIES}


def _num(x, nd: int = 4):
    x = float(x)
    return None if math.isnan(x) else round(x, nd)


def _feet(values) -> dict[str, float | None]:
    return {f: _num(v) for f, v in zip(_FEET, values)}


def _make_env(cfg, templates: list[Template], dynamics: dyn.Dynamics):
    return A1Env(cfg, fixed_templates=templates, dynamics=dynamics)


@contextlib.contextmanager
def _one_torch_thread():
    """Run the policy on one torch thread, then restore the caller's setting.

    The controller's MLP is small: on the 2-core machine a second torch thread only fights MuJoCo's
    rollout threads and other work (measured: 3.4 ms vs 25 ms per step for 265 robots with the machine
    busy; the 265-robot benchmark batch 2.8-5.2 s vs 9.2 s for 2 simulated seconds).
    """
    torch = sys.modules.get("torch")
    if torch is None:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def policy_eval_config(policy: Policy, num_envs: int, seed: int = 0):
    """``eval_config`` with the policy's own observation options (look-ahead, phase input)."""
    return replace(eval_config(num_envs=num_envs, seed=seed), **getattr(policy, "obs", PAPER).as_dict())


def rollout(templates: list[Template], policy: Controller, seconds: float = 10.0, seed: int = 0, dynamics=None,
            progress=None) -> dict:
    """Run the batch and return the raw (N, ...) arrays: desired/realized (SayTap order), vx, pos, yaw, steps, status.

    Poses are read from ``env.state`` at the start of each step (FULLPHYSICS layout: time, qpos, qvel, ...;
    qpos[0:3] position, qpos[3:7] quaternion w, x, y, z), so a robot's last pose is never the pose the
    environment resets a fallen robot to. ``progress(done_steps, horizon)`` is called once a second of
    simulated time, for a progress bar. A :class:`ReferenceController` steps the physics itself and
    returns the same arrays for the same templates, seed and dynamics.
    """
    if isinstance(policy, ReferenceController):
        return policy.rollout(list(templates), seconds, seed, dyn.resolve(dynamics), progress)
    with _one_torch_thread():
        return _rollout(templates, policy, seconds, seed, dynamics, progress)


def walked(templates: list[Template], policy: Controller) -> tuple[list[Template], np.ndarray]:
    """The templates the robots walk and, per template, the declined cell's name ("" when walked as asked).

    A declined template is walked as a stand (``envelope.stand_for``); a controller without
    ``declines`` walks every template as asked.
    """
    declines = getattr(policy, "declines", None)
    cells = np.array([(declines(t) or "") if declines else "" for t in templates], dtype=object)
    return [stand_for(t) if c else t for t, c in zip(templates, cells)], cells


def _rollout(templates: list[Template], policy: Policy, seconds: float, seed: int, dynamics, progress=None) -> dict:
    preset = dyn.resolve(dynamics)
    n, H = len(templates), int(round(seconds * CONTROL_HZ))
    walks, declined = walked(list(templates), policy)
    asked = declined == ""
    env = _make_env(policy_eval_config(policy, n, seed), walks, preset)
    if hasattr(policy, "bind"):  # a policy that reads the simulator's state (the MPC teacher, train/teacher.py)
        policy.bind(env)
    rec = RawRecorder(templates, H)
    obs, _ = env.observe()
    for k in range(H):
        live = rec.live()
        rec.pose(k, live, env.state[live, 1:1 + env.nq])
        with np.errstate(all="ignore"):
            act = policy.act(obs)
        act = np.where(np.isfinite(act), act, 0.0)
        obs, _, _, _, info = env.step(act)
        # the env's phase bookkeeping and ours must agree, or every contact metric is shifted (a declined
        # robot walks a stand, measured against the template it was asked for)
        same = info["desired"][live][:, TO_SAYTAP] == rec.desired[live, :, k]
        assert same[asked[live]].all(), "desired contact series out of phase"
        rec.after_step(k, live, info["v_base"][live, 0], info["contact"][live], info["fell"][live], info["unstable"][live])
        if progress is not None and ((k + 1) % CONTROL_HZ == 0 or k + 1 == H):
            progress(k + 1, H)
        if not rec.any_alive():
            break
    return {**rec.as_dict(), "declined": declined}


def measure(raw: dict, templates: list[Template], dynamics_name: str = dyn.NOMINAL) -> list[SimResult]:
    """Turn ``rollout``'s arrays into one ``SimResult`` per template (metrics in ``metrics.py``)."""
    d, r, steps, H = raw["desired"], raw["realized"], raw["steps"], raw["horizon"]
    valid = M.valid_mask(steps, H)
    fell = raw["status"] != "ok"
    cmd = np.array([t.velocity for t in templates], dtype=float)
    agree, per_foot = M.contact_agreement(d, r, valid), M.contact_agreement(d, r, valid, per_foot=True)
    kappa = M.contact_kappa(d, r, valid)
    st, sw = M.stance_recall(d, r, valid), M.swing_recall(d, r, valid)
    st_f, sw_f = M.stance_recall(d, r, valid, per_foot=True), M.swing_recall(d, r, valid, per_foot=True)
    chance = M.chance_agreement(d)
    mvx = M.mean_vx(raw["vx"], valid, SETTLE)
    err = M.vx_error(mvx, cmd)
    heading = M.heading_drift_deg(raw["yaw"], valid, SETTLE)
    lateral = M.lateral_drift_m(raw["pos"], raw["yaw"], valid)
    t_fall = M.fall_time_s(steps, fell, DT)
    declined = raw.get("declined", [""] * len(templates))  # a reference controller declines nothing
    out = []
    for i, t in enumerate(templates):
        m = int(steps[i])
        out.append(SimResult(
            status=str(raw["status"][i]), fell=bool(fell[i]), contact_agreement=_num(agree[i]),
            contact_agreement_per_foot=_feet(per_foot[i]), mean_vx=_num(mvx[i]), vx_error=_num(err[i]),
            command_vx=t.velocity, steps=m, horizon_steps=int(H), fall_time_s=_num(t_fall[i], 2),
            contact_kappa=_num(kappa[i]), stance_recall=_num(st[i]), swing_recall=_num(sw[i]),
            stance_recall_per_foot=_feet(st_f[i]), swing_recall_per_foot=_feet(sw_f[i]),
            chance_agreement=_num(chance[i]), declined=str(declined[i]) or None,
            declined_ground=getattr(declined[i], "ground", None),  # an envelope's Decline says it
            heading_drift_deg=_num(heading[i], 2), lateral_drift_m=_num(lateral[i], 3),
            dynamics=dynamics_name, vx=raw["vx"][i, :m], desired=d[i, :, :m], realized=r[i, :, :m],
            pos=raw["pos"][i, :m], yaw=raw["yaw"][i, :m]))
    return out


def simulate(templates: list[Template], policy: Controller, seconds: float = 10.0, seed: int = 0,
             dynamics=None, progress=None) -> list[SimResult]:
    """Roll out every template at once (one robot each) for ``seconds``; never raises on a bad template.

    Args:
        templates: the templates, one robot each, all in one batch.
        policy: the controller (a learned ``Policy`` or a ``ReferenceController``).
        seconds: the horizon; contact metrics cover all of it.
        seed: initial-state noise (and the push schedule of the ``push`` preset).
        dynamics: a preset name or ``dynamics.Dynamics`` (None: the nominal model).
        progress: called as ``progress(done_steps, horizon)`` once per simulated second.
    """
    preset = dyn.resolve(dynamics)
    if not templates:
        return []
    return measure(rollout(templates, policy, seconds, seed, preset, progress), templates, preset.name)
