"""``MPCController``: convex MPC on the tiled template's own preview, one simulated A1.

Per control step (50 Hz, or every ``mpc_every`` physics steps): read the true base state, build
the SRB QP over the next N columns of the template (srb.py), solve it (qp.py), keep the first
step's stance forces and (re)plan the swing feet. Per physics step (200 Hz): stance torques
tau = -J^T f from the CURRENT foot Jacobians, swing torques from the task-space law (swing.py).

Actuation: the model's actuators are position servos (kp 20, kv 0.5, force range +-33.5). To make
a servo output the desired torque tau, ctrl = q + (tau + kv qdot) / kp; the model, its force
limits and every dynamics preset stay exactly what the environment uses (no second model), and
MuJoCo's implicit treatment of the kv term adds a little numerical damping, no bias.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from saytap_eval.sim.a1 import CONTROL_DT, PHYSICS_DT, SUBSTEPS

__all__ = ["MPCController", "MPCParams"]

from saytap_eval.sim.controllers.mpc import plan, srb, swing
from saytap_eval.sim.controllers.mpc.params import MPCParams
from saytap_eval.sim.controllers.mpc.qp import QPSolver
from saytap_eval.sim.controllers.mpc.schedule import Schedule

LEGS = ("FR", "FL", "RR", "RL")
FLIGHT_SWING = 0.75
"""``MPCParams.flight_legs`` acts on a swing whose flight is at least this share of it."""
FLIGHT_TUCK = 0.02
"""``MPCParams.flight_legs``: at takeoff the leg is this much (m) shorter than standing, at landing 0."""
FLIGHT_SHORT = 0.09
"""``MPCParams.flight_tuck``: a jump whose com comes down this much (m) or more below the standing
height by the scheduled landing is not tucked for: it lands early on standing legs, as without
``flight_tuck`` (on the 60 training pronks, 4 falls with it, 7 tucking every jump)."""


class MPCController:
    """Convex-MPC controller for one robot running one template.

    Args:
        model: the MjModel the robot is simulated with (preset applied); with ``model_mass`` the
            SRB mass is read from it, and mu from its friction when ``srb.mu`` is None.
        template: the template (SayTap rows; converted to Menagerie order inside).
        params: parameters.
    """

    def __init__(self, model, template, params: MPCParams | None = None):
        import mujoco

        self.m = model
        self.p = params or MPCParams()
        self.sched = Schedule(template, self.p.max_flight)
        self.solver = QPSolver()
        self.trunk = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "trunk")
        self.sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot_site") for leg in LEGS]
        self.thighs = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_thigh") for leg in LEGS]
        self.kp = model.actuator_gainprm[:, 0].copy()
        self.kv = -model.actuator_biasprm[:, 2].copy()
        self.tau_lim = model.actuator_forcerange[:, 1].copy()
        self.hip_body = model.body_pos[self.thighs] + model.body_pos[[model.body_parentid[t] for t in self.thighs]]
        self._jac = np.zeros((3, model.nv))
        self._M = np.zeros((model.nv, model.nv))
        self.timing = {"build": 0.0, "solve": 0.0, "legs": 0.0, "n": 0}
        hips = self.hip_body[:, :2]
        self.support = plan.support_offset(self.sched, hips)
        self.stance_offset = plan.stance_offsets(self.sched, hips, self.p.narrow, self.p.narrow_long, self.p.narrow_ramp)
        self.catch_start, self.catch_until = plan.catch_plan(self.sched, hips, self.p.catch_offset)
        self.catch_steps = self.p.catch_steps_flight if self.sched.max_flight else self.p.catch_steps
        self.p = copy.deepcopy(self.p)  # mass and mu below are per robot
        if self.p.model_mass:
            total = float(model.body_mass[1:].sum())  # body_subtreemass is not updated by dynamics.apply
            self.p.srb.inertia = self.p.srb.inertia * total / self.p.srb.mass
            self.p.srb.mass = total
        if self.p.srb.mu is None:
            floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
            foot = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "FR_foot")
            mu = max(model.geom_friction[floor, 0], model.geom_friction[foot, 0])
            self.p.srb.mu = float(self.p.friction_margin * mu)
        self.forces = np.zeros((4, 3))
        flight = self.sched.max_flight * CONTROL_DT
        self.height = self.p.com_height + min(self.p.flight_raise, srb.GRAVITY * flight**2 / 8)
        swings = plan.flight_swings(self.sched, FLIGHT_SWING)
        self.flight_swing = swings if self.p.flight_legs else np.zeros_like(swings)
        self.v_cap = plan.stroke_speed(self.sched, self.p.max_stroke, swings)

    def _caught(self, i: int, k: int) -> bool:
        """True while leg i's shortened first swing is over and it stands until its scheduled touchdown."""
        return self.catch_start[i] + self.catch_steps <= k < self.catch_until[i]

    def reset(self, data) -> None:
        """Remember the initial heading and position (call after the initial state is set)."""
        import mujoco

        mujoco.mj_forward(self.m, data)
        self.yaw0 = srb.euler_zyx(data.xmat[self.trunk].reshape(3, 3))[2]
        self.p_des = self._com(data)[:2].copy()
        self.liftoff = data.site_xpos[self.sites].copy()
        self.footholds = self.liftoff[:, :2].copy()
        self.x_prev, self.index_prev = None, None
        self.t = 0.0
        self.landed = np.zeros(4, dtype=bool)  # a leg lands once at the start, on its narrowed foothold
        self.early = np.zeros(4, dtype=bool)  # flight_legs: down before its scheduled stance

    # -- state --------------------------------------------------------------------------------
    def _com(self, d) -> np.ndarray:
        """Whole-robot com from body masses and positions. Not ``subtree_com``: MuJoCo divides by
        ``body_subtreemass``, a compile-time constant that ``dynamics.apply`` (payload) leaves stale,
        which put the payload robot's com 2.4 cm too high and it sagged to the fall height."""
        w = self.m.body_mass[1:]
        return (w[:, None] * d.xipos[1:]).sum(axis=0) / w.sum()

    def _state(self, d):
        R = d.xmat[self.trunk].reshape(3, 3)
        rpy = srb.euler_zyx(R)
        rpy[2] = self.yaw0 + np.arctan2(np.sin(rpy[2] - self.yaw0), np.cos(rpy[2] - self.yaw0))
        com = self._com(d)
        w = R @ d.qvel[3:6]
        v = d.qvel[0:3].copy()
        return R, np.concatenate([rpy, com, w, v, [-srb.GRAVITY]])

    def _v_cmd(self) -> float:
        ramp = min(1.0, self.t / self.p.ramp_s) if self.p.ramp_s > 0 else 1.0
        return float(np.clip(self.sched.velocity, -self.v_cap, self.v_cap)) * ramp

    # -- MPC ----------------------------------------------------------------------------------
    def solve_mpc(self, d, k: int) -> None:
        """Build and solve the QP for control step k; sets ``self.forces`` (4, 3)."""
        t0 = time.perf_counter()
        sp, N, dt = self.p.srb, self.p.srb.horizon, self.p.srb.dt
        R, x0 = self._state(d)
        if not self.p.hold_heading:
            self.yaw0 = float(x0[2])  # the current yaw, unwrapped about the previous reference
        if self.p.hold_position == "never" or (self.p.hold_position == "standing" and self.sched.velocity != 0):
            self.p_des = x0[3:5].copy()
        Rz = srb.rot_z(self.yaw0)
        v_w = Rz[:2, :2] @ np.array([self._v_cmd(), 0.0])
        # xy target: integrates the command, shifted to the support centroid, leashed to the com
        self.p_des += v_w * CONTROL_DT * (self.p.mpc_every / SUBSTEPS)
        lead = self.p_des - x0[3:5]
        dist = np.linalg.norm(lead)
        if dist > self.p.max_lead:
            self.p_des = x0[3:5] + lead * self.p.max_lead / dist
        offset = Rz[:2, :2] @ (self.p.support_shift * self.support)
        ts = dt * (1 + np.arange(N))
        ref = np.zeros((N, 13))
        ref[:, 2] = self.yaw0
        ref[:, 3:5] = self.p_des + offset + ts[:, None] * v_w
        ref[:, 5] = self.height
        ref[:, 9:11] = v_w
        cols = (k + 1 + np.arange(N)) % self.sched.T
        for j in np.flatnonzero(self.sched.flight_len[cols]):  # ballistic reference through flights
            F = self.sched.flight_len[cols[j]] * dt
            t_air = (self.sched.flight_pos[cols[j]] + 1) * dt
            vz0 = srb.GRAVITY * F / 2
            ref[j, 5] = self.height + vz0 * t_air - srb.GRAVITY * t_air**2 / 2
            ref[j, 11] = vz0 - srb.GRAVITY * t_air
        ref[:, 12] = -srb.GRAVITY
        contacts = self.sched.horizon(k, N)
        for i in np.flatnonzero(self.catch_until > k):
            ks = k + np.arange(N)
            contacts[(ks >= self.catch_start[i] + self.catch_steps) & (ks < self.catch_until[i]), i] = True
        for i in np.flatnonzero(self.early):  # flight_legs: an early touchdown stands until its stance
            contacts[: self.sched.steps_to_touchdown(i, k), i] = True
        hold = self.sched.always_up & (self.t < self.p.startup_s)
        if hold.any():  # startup: the always-up legs stay down until startup_s
            steps_left = int(np.ceil((self.p.startup_s - self.t) / dt))
            contacts[:steps_left, hold] = True
        feet = d.site_xpos[self.sites]
        arms = np.zeros((N, 4, 3))
        com_plan = x0[3:6] + ts[:, None] * np.array([*v_w, 0.0])
        com_plan[:, 2] = x0[5]
        for i in range(4):
            first_swing = np.flatnonzero(~contacts[:, i])
            cont = first_swing[0] if len(first_swing) else N  # stance steps continuing from now
            for j in range(N):
                if j < cont and contacts[0, i]:
                    foot = feet[i]
                else:
                    hip = com_plan[j, :2] + Rz[:2, :2] @ (self.hip_body[i, :2] + self.stance_offset[i])
                    foot = np.array([*(hip + v_w * self.sched.stance_steps[i] * dt / 2), 0.0])
                    if not contacts[0, i]:
                        foot[:2] = self.footholds[i]
                arms[j, i] = foot - com_plan[j]
        qp = srb.build_qp(x0, ref, R, arms, contacts, sp)
        t1 = time.perf_counter()
        guess = self._warm(qp["index"], qp["lb"], qp["ub"])
        x = self.solver.solve(qp["H"], qp["g"], qp["C"], qp["l"], qp["u"], qp["lb"], qp["ub"], guess)
        t2 = time.perf_counter()
        self.x_prev, self.index_prev = x, qp["index"]
        self.forces = srb.forces_by_leg(x, qp["index"], 0)
        self.timing["build"] += t1 - t0
        self.timing["solve"] += t2 - t1
        self.timing["n"] += 1

    def _warm(self, index, lb, ub):
        """Previous solution shifted by one horizon step (same leg, next step), else the weight shared out."""
        n_st = np.bincount(index[:, 0], minlength=self.p.srb.horizon) if len(index) else np.zeros(1)
        guess = np.zeros(3 * len(index))
        for t, (j, _i) in enumerate(index):
            guess[3 * t + 2] = self.p.srb.mass * srb.GRAVITY / max(1, n_st[j])
        if self.x_prev is not None:
            prev = {(int(j), int(i)): t for t, (j, i) in enumerate(self.index_prev)}
            for t, (j, i) in enumerate(index):
                s = prev.get((int(j) + 1, int(i)))
                if s is not None:
                    guess[3 * t:3 * t + 3] = self.x_prev[3 * s:3 * s + 3]
        return np.clip(guess, lb, ub)

    # -- legs ---------------------------------------------------------------------------------
    def leg_torques(self, d, k: int, sub: int, touch: np.ndarray) -> np.ndarray:
        """(12,) joint torques for physics substep ``sub`` of control step k (after mj_step1)."""
        import mujoco

        sp = self.p.swing
        mujoco.mj_fullM(self.m, d, self._M)
        R = d.xmat[self.trunk].reshape(3, 3)
        Rz = srb.rot_z(self.yaw0)
        v_w = Rz[:2, :2] @ np.array([self._v_cmd(), 0.0])
        contact = self.sched.contact(k) | (self.sched.always_up & (self.t < self.p.startup_s))
        contact |= np.array([self._caught(i, k) for i in range(4)])
        flight = self._flight_share(k, sub)
        flight_swing = self.flight_swing[:, self.sched.column(k)]
        if self.p.flight_legs:
            self.early &= ~self.sched.contact(k)  # its scheduled stance takes over
            if flight is not None and (flight > 0.5 or d.qvel[2] < 0):  # coming down, not still pushing off
                self.early |= touch & flight_swing
            contact |= self.early
        com_z = self._com(d)[2] if flight_swing.any() else None  # once per substep, not per leg
        tuck = self._tuck(d, com_z, flight, k) if com_z is not None else 0.0
        tau = np.zeros(12)
        v_base = d.qvel[0:3]
        w_world = R @ d.qvel[3:6]
        for i in range(4):
            dofs = slice(6 + 3 * i, 9 + 3 * i)
            mujoco.mj_jacSite(self.m, d, self._jac, None, self.sites[i])
            J = self._jac[:, dofs]
            foot = d.site_xpos[self.sites[i]]
            if touch[i]:
                self.landed[i] = True
            if contact[i] and not self.landed[i]:  # initial drop: place the foot on its stance spot
                self.liftoff[i] = foot
                hip = d.xpos[self.trunk][:2] + Rz[:2, :2] @ (self.hip_body[i, :2] + self.stance_offset[i])
                p_d = np.array([*hip, sp.foot_z - sp.land_depth])
                vel = self._jac @ d.qvel
                tau[3 * i:3 * i + 3] = swing.swing_torque(J, self._M[dofs, dofs], d.qfrc_bias[dofs], foot, vel, p_d,
                                                          np.array([0.0, 0.0, -0.3]), np.zeros(3), sp)
                continue
            if contact[i]:
                self.liftoff[i] = foot
                # + the leg's own bias forces (gravity of thigh and calf): the SRB lumps the legs
                # into the body, so without this the feet deliver less than f (payload: 4 cm sag)
                tau[3 * i:3 * i + 3] = swing.stance_torque(J, self.forces[i]) + d.qfrc_bias[dofs]
                continue
            vel = self._jac @ d.qvel
            M, bias = self._M[dofs, dofs], d.qfrc_bias[dofs]
            if self.sched.always_up[i]:
                rel = self.hip_body[i] + np.array(sp.raised)
                p_d = d.xpos[self.trunk] + R @ rel
                v_d = v_base + np.cross(w_world, R @ rel)
                a_d = np.zeros(3)
            else:
                pos, length = self.sched.run(i, k)
                if self.catch_start[i] <= k < self.catch_until[i]:
                    length = min(length, self.catch_steps)
                dur = length * CONTROL_DT
                t = pos * CONTROL_DT + sub * PHYSICS_DT
                if touch[i] and t > 0.6 * dur:  # early touchdown: hold the foot where it is
                    p_d, v_d, a_d = foot.copy(), np.zeros(3), np.zeros(3)
                else:
                    if sub == 0 or pos == 0:
                        self._plan_foothold(d, i, k, v_w)
                    p_d, v_d, a_d = swing.foot_curve(t, dur, self.liftoff[i], self.footholds[i], sp)
                    if flight_swing[i]:  # the standing leg length below the com, tucked at takeoff
                        p_d[2] = com_z - (self.height - sp.foot_z) + tuck
                        v_d[2], a_d[2] = d.qvel[2], 0.0
            tau[3 * i:3 * i + 3] = swing.swing_torque(J, M, bias, foot, vel, p_d, v_d, a_d, sp)
        if self.p.passive_comp:
            tau -= d.qfrc_passive[6:18]
        return np.clip(tau, -self.tau_lim, self.tau_lim)

    def _tuck(self, d, com_z: float, flight: float | None, k: int) -> float:
        """How much shorter than standing a flight swing's leg is (m): ``FLIGHT_TUCK`` at takeoff to 0
        at the landing, or with ``flight_tuck`` at least what lands the foot at the scheduled time on
        the com's ballistic path from now (up to ``flight_tuck``; none past ``FLIGHT_SHORT``)."""
        if flight is None:
            return 0.0
        tuck = FLIGHT_TUCK * (1.0 - flight)
        if self.p.flight_tuck > 0:
            left = (1.0 - flight) * self.sched.flight_len[self.sched.column(k)] * CONTROL_DT
            z_land = com_z + d.qvel[2] * left - srb.GRAVITY * left**2 / 2
            need = self.height - z_land
            if need <= FLIGHT_SHORT:  # a jump further short lands early, on standing legs
                tuck = max(tuck, min(need, self.p.flight_tuck))
        return tuck

    def _flight_share(self, k: int, sub: int) -> float | None:
        """How far physics substep ``sub`` of step k is into a flight phase (0 at takeoff, 1 at the
        scheduled landing), or None outside flights."""
        c = self.sched.column(k)
        if not self.sched.flight_len[c]:
            return None
        return (self.sched.flight_pos[c] + (sub + 1) / SUBSTEPS) / self.sched.flight_len[c]

    def _plan_foothold(self, d, i: int, k: int, v_w: np.ndarray) -> None:
        Rz = srb.rot_z(srb.euler_zyx(d.xmat[self.trunk].reshape(3, 3))[2])
        remaining = self.sched.steps_to_touchdown(i, k) * CONTROL_DT
        hip = d.xpos[self.trunk][:2] + Rz[:2, :2] @ (self.hip_body[i, :2] + self.stance_offset[i]) + v_w * remaining
        wz = (d.xmat[self.trunk].reshape(3, 3) @ d.qvel[3:6])[2]
        t_st = self.sched.stance_steps[i] * CONTROL_DT
        self.footholds[i] = swing.foothold(hip, d.qvel[0:2], v_w, t_st, wz, self.height, self.p.swing)

    # -- stepping -----------------------------------------------------------------------------
    def step(self, d, k: int) -> None:
        """Advance the simulation by one control step (SUBSTEPS physics steps) under control."""
        import mujoco

        for sub in range(SUBSTEPS):
            touch = d.sensordata[0:4] > 1.0
            mujoco.mj_step1(self.m, d)
            if (k * SUBSTEPS + sub) % self.p.mpc_every == 0:
                self.solve_mpc(d, k)
            t0 = time.perf_counter()
            tau = self.leg_torques(d, k, sub, touch)
            q, qd = d.qpos[7:19], d.qvel[6:18]
            d.ctrl[:] = q + (tau + self.kv * qd) / self.kp
            self.timing["legs"] += time.perf_counter() - t0
            mujoco.mj_step2(self.m, d)
            self.t += PHYSICS_DT
