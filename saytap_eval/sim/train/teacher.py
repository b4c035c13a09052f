"""The reference MPC as a teacher: its joint targets for every robot of an ``A1Env``, held for a step.

The student acts through the environment's position servos with one target per 50 Hz control step
(``A1Env.step``: target = default pose + action_scale * action). So the teacher acts the same way:
at the start of each control step it computes the MPC's joint torques for the current state
(``MPCController.solve_mpc`` and ``leg_torques`` at substep 0) and turns them into the servo target
that gives them, ctrl = q + (tau + kv qdot) / kp; the environment then holds that target for the
step's four physics steps, latency and pushes included. Its labels therefore live in the student's
action space exactly, and a label for a state the student reached costs one MPC solve (DAgger).
With ``fit`` the target is instead fitted to the four targets the reference itself would set over
the step (it sets one per physics step), predicted on the teacher's copy of the robot.

The environment randomizes actuation latency: the first L substeps of a step still hold the
previous target, so a target set now acts on substeps L..L+3 from now. With ``latency`` the
teacher predicts the state that many substeps ahead (its own MuJoCo copy, stepped under the held
target: delay compensation, as model-based controllers on hardware do) and solves there: ``ROBOT``
predicts each robot's own latency, an integer the same on every robot; 0 (the default, as the
labels were made until 2026-12-20) solves at the current state.

The teacher reads privileged state (the true base state, the model's mass, friction, damping and
latency); the student sees only its observation. Each robot's controller is rebuilt when the environment
assigns it a template (``A1Env.phase`` is 0 only right after an assignment).

With a ``screen`` (``SCREENS``) the teacher first walks each newly assigned template alone on the
nominal robot for ``screen_s`` seconds (the reference's own rollout, ``controllers.mpc.rollout``,
with the teacher's params, seed 0). Where it falls, ``"stand"`` labels the episode with the teacher
standing still instead (four feet down, velocity 0): what a controller should do with a pattern its
teacher cannot walk is decline it, not copy a fall. The student still observes the template it was
given. ``"drop"`` labels the template as given and says which robots it fell on
(:attr:`MPCTeacher.abstaining`): the label collection drops their labels, so that a template the
teacher cannot walk teaches the student nothing, neither a fall nor a stand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from saytap_eval.language.constants import MENAGERIE_TO_SAYTAP
from saytap_eval.language.template import Template
from saytap_eval.sim.a1 import CONTROL_DT, PHYSICS_DT, SUBSTEPS
from saytap_eval.sim.controllers.base import Policy
from saytap_eval.sim.obs import PAPER, ObsOptions

TO_SAYTAP = list(MENAGERIE_TO_SAYTAP)
ROBOT = "robot"
"""``latency`` value: the teacher predicts each robot's own actuation latency ahead."""
SCREENS = ("off", "stand", "drop")
"""A teacher's screen (``MPCTeacher``'s ``screen``): none, label a stand, drop the labels."""


def check_latency(latency) -> int | str:
    """``latency`` if it is ``ROBOT`` or a whole number of substeps 0..SUBSTEPS, else ValueError."""
    if latency == ROBOT or (isinstance(latency, int) and not isinstance(latency, bool) and 0 <= latency <= SUBSTEPS):
        return latency
    raise ValueError(f"the teacher's latency must be {ROBOT!r} or 0..{SUBSTEPS} substeps, got {latency!r}")


def env_template(env, i: int) -> Template:
    """Robot i's current template, rebuilt from the environment's Menagerie-order pattern."""
    rows = env.pattern[i, :, : env.T[i]][TO_SAYTAP]  # the env stores FR, FL, RR, RL; templates are FL, FR, RL, RR
    return Template(np.asarray(rows, dtype=np.uint8), float(env.cmd_vx[i]))


@dataclass(frozen=True)
class TeacherSettings:
    """The distillation teacher's settings, one object from ``DistillConfig.teacher`` to the workers.

    Attributes:
        position, heading: ``MPCParams.hold_position`` and ``hold_heading``.
        mu: the friction coefficient of its force pyramid on every model (None: each model's own).
        latency: ``MPCTeacher``'s ``latency`` (``check_latency``).
        fields: (name, value) pairs of ``params.override``, set last.
        fit: ``MPCTeacher``'s ``fit`` (the step's target fitted to the reference's four; ``DistillConfig``'s
            default since 2026-12-21, off here so that a bare TeacherSettings is the plain held teacher).
        screen, screen_s: ``MPCTeacher``'s (``"off"``: every template is labelled as given).
    """

    position: str = "standing"
    heading: bool = False
    mu: float | None = None
    latency: int | str = 0
    fields: tuple = ()
    fit: bool = False
    screen: str = "off"
    screen_s: float = 0.0

    def params(self):
        """The teacher's ``MPCParams``; ValueError on a bad field or value."""
        from saytap_eval.sim.controllers.mpc.params import MPCParams, override
        from saytap_eval.sim.controllers.mpc.srb import SRBParams

        return override(MPCParams(hold_position=self.position, hold_heading=self.heading,
                                  srb=SRBParams(mu=self.mu)), self.fields)

    def build(self, obs: ObsOptions) -> MPCTeacher:
        """The teacher for an environment with the observation options ``obs``."""
        return MPCTeacher(self.params(), obs=obs, latency=self.latency, fit=self.fit, screen=self.screen,
                          screen_s=self.screen_s)


class MPCTeacher(Policy):
    """Zero-order-hold MPC targets for the robots of one environment (bind it first).

    Args:
        params: ``MPCParams`` (None: the reference controller's defaults).
        obs: the observation options of the environment it is bound to (a student's).
        latency: solve at the state predicted this many substeps ahead: ``ROBOT``, each robot's
            own latency; an integer, the same on every robot (labels that do not depend on a
            latency the student cannot observe: a controller tuned for the mean delay); 0, none.
        fit: the target is fitted to the step (``_fitted``): the reference runs the step's four
            substeps on the teacher's copy, setting a servo target at each as it does when it
            walks, and the label is their mean. False: the target for substep 0's torques aimed at
            the step's mean position (q + 1.5 dt qdot), the labels until 2026-12-21. Measured on
            the wide suite's 30 bounds of T 26-30 (nominal, 10 s): 3 falls against 11, agreement
            0.90 against 0.64 (the reference, which sets its target every substep: 2 falls).
        screen: what the teacher does with a template it falls on walked alone first (the module
            docstring): ``"off"``, no walk; ``"stand"``, labels the episode standing still;
            ``"drop"``, labels it as given and marks its robots (:attr:`abstaining`).
        screen_s: how long that walk is (s; a screen needs one).

    Attributes:
        failures: solves that raised (the robot held the default pose for that step).
        screened, declined: templates screened since ``bind`` (one per assignment) and how many of
            them the teacher fell on (whose episodes it labels standing still, or marks).
    """

    name = "mpc-hold"

    def __init__(self, params=None, obs: ObsOptions = PAPER, latency: int | str = 0, fit: bool = False,
                 screen: str = "off", screen_s: float = 0.0):
        from saytap_eval.sim.controllers.mpc.params import MPCParams

        if screen not in SCREENS:
            raise ValueError(f"the teacher's screen must be one of {', '.join(SCREENS)}, got {screen!r}")
        if not 0.0 <= screen_s <= 600.0:
            raise ValueError(f"the teacher's screen_s must be 0..600 s, got {screen_s!r}")
        if (screen == "off") != (screen_s == 0):
            raise ValueError(f"a teacher's screen walks each template alone for screen_s > 0 s, and only a screen "
                             f"does: got screen {screen!r} with screen_s {screen_s!r}")
        self.screen, self.screen_s = screen, float(screen_s)
        self.params = params or MPCParams()
        self.fit = fit
        self.obs = obs
        self.latency = check_latency(latency)
        self.env = None
        self.lead = 1.5

    def bind(self, env) -> None:
        """Attach to an environment (``sim.rollout`` calls this for a policy that has it)."""
        import mujoco

        self.env = env
        self._datas = {}
        self._ctrl = [None] * env.N
        self._mj = mujoco
        self.failures = 0
        self.screened = self.declined = 0
        self._declined = np.zeros(env.N, dtype=bool)
        self._verdicts: dict = {}

    def _data(self, model):
        d = self._datas.get(id(model))
        if d is None:
            d = self._datas[id(model)] = (model, self._mj.MjData(model))
        return d[1]

    def targets(self) -> np.ndarray:
        """(N, 12) joint position targets (Menagerie order) for the environment's current states."""
        from saytap_eval.sim.controllers.mpc.controller import MPCController

        env, mj = self.env, self._mj
        out = np.tile(env.default, (env.N, 1))
        latency = env.latency if self.latency == ROBOT else np.full(env.N, self.latency, dtype=int)
        if self.screen != "off":
            self._screen(np.flatnonzero(env.phase == 0))
        for i in range(env.N):
            m = env.models[i]
            d = self._data(m)
            mj.mj_setState(m, d, env.state[i], mj.mjtState.mjSTATE_FULLPHYSICS)
            mj.mj_forward(m, d)
            k = int(env.phase[i])
            c = self._ctrl[i]
            if k == 0 or c is None or c.m is not m:
                c = self._ctrl[i] = MPCController(m, self._template(i), self.params)
                c.reset(d)
            if latency[i]:  # the held target acts first: solve where it leaves the robot
                d.ctrl[:] = env.prev_targets[i]
                for _ in range(int(latency[i])):
                    mj.mj_step(m, d)
                mj.mj_forward(m, d)
            first = k * SUBSTEPS + int(latency[i])
            step, sub = divmod(first, SUBSTEPS)
            try:
                touch = d.sensordata[0:4] > 1.0
                c.solve_mpc(d, step)
                if self.fit:
                    out[i] = self._fitted(c, m, d, first)
                    continue
                tau = c.leg_torques(d, step, sub, touch)
            except Exception:  # noqa: BLE001  (a failed solve on a wild state: hold the default pose)
                self.failures += 1
                self._ctrl[i] = None
                continue
            c.t += CONTROL_DT
            q, qd = d.qpos[7:19], d.qvel[6:18]
            # the servo applies kp (ctrl - q_j) - kv qd_j at the step's four physics states j = 0..3:
            # aim at their mean position, q + 1.5 dt qd, so the step's mean torque is the MPC's
            out[i] = q + self.lead * PHYSICS_DT * qd + (tau + c.kv * qd) / c.kp
        return out

    @property
    def abstaining(self) -> np.ndarray:
        """(N,) bool: the robots whose current template the teacher fell on walked alone (screen
        ``"drop"``: their labels are not to be kept; all False otherwise)."""
        return self._declined & (self.screen == "drop")

    def _template(self, i: int) -> Template:
        """Robot i's template as the teacher walks it: a stand where it declined the given one
        (screen ``"drop"``: the given one; its labels are dropped instead)."""
        if self._declined[i] and self.screen == "stand":
            return Template(np.ones((4, int(self.env.T[i])), dtype=np.uint8), 0.0)
        return env_template(self.env, i)

    def _screen(self, idx: np.ndarray) -> None:
        """Walk the templates just assigned to robots ``idx`` alone (``screen_s``, nominal robot,
        seed 0; each distinct template once) and mark the robots whose template the teacher fell on."""
        if not len(idx):
            return
        from saytap_eval.sim.controllers.mpc.rollout import rollout

        temps = {int(i): env_template(self.env, int(i)) for i in idx}
        new = list(dict.fromkeys(t for t in temps.values() if t not in self._verdicts))  # Template hashes by value
        if new:
            raw = rollout(new, self.screen_s, 0, params=self.params)
            self._verdicts.update(zip(new, (raw["status"] != "ok").tolist()))
        for i, t in temps.items():
            self._declined[i] = self._verdicts[t]
        self.screened += len(temps)
        self.declined += int(self._declined[list(temps)].sum())

    def _fitted(self, c, m, d, first: int) -> np.ndarray:
        """The one target nearest, in least squares, to the reference's own four (``fit``).

        The reference (``MPCController.step``) sets a new servo target at every physics step; run it
        so on the teacher's copy for the substeps the label will act on, and return the mean of its
        targets: the held target whose torque kp (u - q_j) - kv qd_j is nearest to the reference's
        at the four states it passes (equal gains on every substep). With a latency the four may
        reach into the next control step, whose MPC solve is not redone here: the forces of this
        step's solve hold for all four (one solve per label, as without ``fit``).
        """
        mj = self._mj
        targets = np.empty((SUBSTEPS, 12))
        for j in range(SUBSTEPS):
            step, sub = divmod(first + j, SUBSTEPS)
            touch = d.sensordata[0:4] > 1.0
            mj.mj_step1(m, d)
            tau = c.leg_torques(d, step, sub, touch)
            q, qd = d.qpos[7:19], d.qvel[6:18]
            targets[j] = q + (tau + c.kv * qd) / c.kp
            d.ctrl[:] = targets[j]
            mj.mj_step2(m, d)
            c.t += PHYSICS_DT
        return targets.mean(axis=0)

    def act(self, obs: np.ndarray) -> np.ndarray:
        """The actions whose targets are the MPC's (``obs`` is unused: the teacher reads the state)."""
        if self.env is None:
            raise RuntimeError("MPCTeacher.act before bind(env)")
        return (self.targets() - self.env.default) / self.env.cfg.action_scale
