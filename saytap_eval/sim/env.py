"""A batch of N simulated A1 robots on the CPU, stepped with ``mujoco.rollout`` (paper Sec. 3.2).

Each 50 Hz control step runs 4 physics steps of 0.005 s with position servos (PD, kp 20, kd 0.5)
holding targets = default pose + 0.25 * action. Joint and foot order inside the simulator and
the policy is Menagerie's (FR, FL, RR, RL); templates arrive in SayTap order and are converted
once, in ``set_templates``/``_resample``; realized contacts leave through ``contacts_saytap``.

Observation (65, the paper's): base angular velocity * 0.25, gravity in the base frame, command
(vx * 2, 0, 0), joint positions minus default, joint velocities * 0.05, last action, and the
desired contacts of steps t+1..t+5 taken cyclically (5 steps x 4 feet). The critic also gets
the base linear velocity * 2 (68 values). ``SimConfig.look_ahead`` and ``phase_input`` (obs.py)
change the window's length and append the cycle position; their defaults give exactly the above.
``RewardScales.foot_clearance`` (off by default) adds a swing-foot height term (rewards.py), its
foot heights computed from the state by kinematics.py. ``SimConfig.privileged_critic`` (off by
default) appends 16 values to the critic's observation only (privileged.py). ``SimConfig.obs_history``
H (off by default) appends the noisy proprioception the robot observed at its H previous steps.
"""

from __future__ import annotations

import copy
import hashlib
from dataclasses import asdict

import numpy as np

from saytap_eval.language.constants import MENAGERIE_TO_SAYTAP, saytap_to_menagerie
from saytap_eval.language.template import Template
from saytap_eval.sim import dynamics as dyn
from saytap_eval.sim import patterns as wide
from saytap_eval.sim import rewards
from saytap_eval.sim.a1 import CONTROL_DT, DEFAULT_POSE, OBS_SCALES, TORQUE_LIMIT
from saytap_eval.sim.config import SimConfig
from saytap_eval.sim.kinematics import FootKinematics
from saytap_eval.sim.model import load_model
from saytap_eval.sim.obs import BASE_DIM, PROPRIO, ObsOptions
from saytap_eval.sim.privileged import PrivilegedObs

MAX_T = 200
DT = CONTROL_DT
NOISE = np.concatenate([np.full(3, 0.25), np.full(3, 1.0), np.zeros(3), np.full(12, 1.0), np.full(12, 0.05),
                        np.zeros(32)])  # App. D table ranges per observation entry (command, action, contacts: none)


def noise_vector(opts: ObsOptions) -> np.ndarray:
    """``NOISE`` for an observation with these options: the window and the phase are exact, no noise
    (nor is any added to the history, which repeats values noised when they were observed)."""
    return np.concatenate([NOISE[:BASE_DIM], np.zeros(opts.dim - BASE_DIM)])


def quat_rotate_inv(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate world vectors v (N, 3) into the frames of unit quaternions q (N, 4; w, x, y, z)."""
    w, xyz = q[:, :1], q[:, 1:]
    t = 2.0 * np.cross(xyz, v)
    return v - w * t + np.cross(xyz, t)


def _template_seed(t: Template) -> int:
    return int(hashlib.sha256((",".join(t.rows()) + f"|{t.velocity}").encode()).hexdigest()[:8], 16)


class A1Env:
    """N robots. ``step(actions)`` returns (obs, critic_obs, reward, done, info) and resets finished robots.

    Args:
        cfg: the environment's configuration.
        fixed_templates: one template per robot (evaluation); None samples from ``cfg.distribution``.
        dynamics: a preset (``dynamics.get_preset``) every robot runs on, for evaluation; None is the
            nominal model (or, with ``cfg.dynamics_randomization``, a random bank of variants).
    """

    def __init__(self, cfg: SimConfig, fixed_templates: list[Template] | None = None,
                 dynamics: dyn.Dynamics | None = None):
        import mujoco
        from mujoco import rollout

        self.cfg = cfg
        self.N = cfg.num_envs
        self.rng = np.random.default_rng(cfg.seed)
        self.dynamics = dynamics
        source = dynamics.model_source if dynamics is not None else cfg.model_source
        self.model = load_model(cfg.joint_damping, source)
        self._pool = rollout.Rollout(nthread=cfg.nthread)
        self._datas = [mujoco.MjData(self.model) for _ in range(max(1, cfg.nthread))]
        self.families = wide.families(cfg.distribution)
        self._family_weights = wide.family_weights(cfg.distribution, cfg.paper_share, cfg.family_boost)
        self.obs_opts = cfg.obs
        self._noise = noise_vector(self.obs_opts)
        self._weights = asdict(cfg.rewards)
        self._termination = self._weights.pop("termination")  # added after the clip (rewards.with_termination)
        self._low_height = self._weights.pop("low_height")  # after the clip too (rewards.with_penalty)
        # the optional clearance term needs foot heights, computed only while its weight is not 0
        self._feet = FootKinematics(self.model) if self._weights.get("foot_clearance") else None
        self._unstable = np.array([f in wide.UNSTABLE_FAMILIES for f in self.families])
        self._gain_models, self._variants = self._make_models()
        self._latency = np.array([v.latency_substeps for v in self._variants], dtype=int)
        self._pushed = np.array([v.push is not None for v in self._variants], dtype=bool)
        self._privileged = PrivilegedObs(self.model, self._variants, cfg.randomization) if cfg.privileged_critic else None
        pushing = [v for v in self._variants if v.push is not None]
        self.pushes = dyn.Pushes(pushing[0].push_interval_s, pushing[0].push, DT) if pushing else None
        self.model_idx = np.zeros(self.N, dtype=int)
        self.nstate = mujoco.mj_stateSize(self.model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self.nq, self.nv = self.model.nq, self.model.nv
        self.default = np.array(DEFAULT_POSE)
        d = mujoco.MjData(self.model)
        d.qpos[2] = cfg.init_height
        d.qpos[3] = 1.0
        d.qpos[7:] = self.default
        self._home = np.empty(self.nstate)
        mujoco.mj_getState(self.model, d, self._home, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        assert np.allclose(self._home[1:1 + self.nq], d.qpos), "unexpected FULLPHYSICS state layout"
        self.state = np.tile(self._home, (self.N, 1))
        self.models = [self._gain_models[0]] * self.N
        self.prev_targets = np.tile(self.default, (self.N, 1))
        self.pattern = np.zeros((self.N, 4, MAX_T), dtype=np.uint8)  # Menagerie foot order
        self.T = np.ones(self.N, dtype=int)
        self.phase = np.zeros(self.N, dtype=int)
        self.gait = np.zeros(self.N, dtype=int)
        self.cmd_vx = np.zeros(self.N)
        self.last_action = np.zeros((self.N, 12))
        self.episode_len = np.zeros(self.N, dtype=int)
        self.since_resample = np.zeros(self.N, dtype=int)
        self.contact = np.zeros((self.N, 4), dtype=bool)
        self.fixed = fixed_templates
        self._mined: dict[str, list[Template]] = {}  # mix_in's pool, by family
        self._mined_share = 0.0
        self._hist = np.zeros((self.N, self.obs_opts.obs_history, len(PROPRIO)))  # most recent first
        self._hist_fresh = np.ones(self.N, dtype=bool)  # rows whose history restarts at the next observation
        self._proprio = np.zeros((self.N, len(PROPRIO)))  # the last observation's, as the robot saw it
        self.reset(np.arange(self.N))

    # -- set-up -------------------------------------------------------------------------------
    def _make_models(self) -> tuple[list, list[dyn.Dynamics]]:
        """Model copies robots draw from, and the variant each one is.

        Evaluation: one model (the nominal gains, with ``dynamics`` applied). Training: the 4 x 4
        (kp, kd) gain buckets (App. D), or with ``dynamics_randomization`` a bank of random variants,
        a ``nominal_share`` of them with the nominal physics and random gains only.
        """
        cfg = self.cfg
        if not cfg.randomize:
            variant = self.dynamics or dyn.get_preset(dyn.NOMINAL)
            return [dyn.apply(copy.copy(self.model), variant, cfg.kp, cfg.kd, TORQUE_LIMIT)], [variant]
        if not cfg.dynamics_randomization:
            b = max(1, cfg.gain_buckets)
            kps = cfg.kp + np.linspace(*cfg.kp_range, b)
            kds = cfg.kd + np.linspace(*cfg.kd_range, b)
            nominal = dyn.get_preset(dyn.NOMINAL)
            models = [dyn.set_gains(copy.copy(self.model), kp, kd) for kp in kps for kd in kds]
            return models, [nominal] * len(models)
        r, g = cfg.randomization, np.random.default_rng([cfg.seed, 1])
        models, variants = [], []
        for k in range(r.bank):
            v = dyn.get_preset(dyn.NOMINAL) if k < round(r.nominal_share * r.bank) else dyn.draw(g, r)
            kp, kd = cfg.kp + g.uniform(*cfg.kp_range), cfg.kd + g.uniform(*cfg.kd_range)
            models.append(dyn.apply(copy.copy(self.model), v, kp, kd, TORQUE_LIMIT))
            variants.append(v)
        return models, variants

    def set_templates(self, templates: list[Template]) -> None:
        """Fix one template per robot (SayTap rows) for evaluation; velocities come with them."""
        assert len(templates) == self.N
        self.fixed = templates
        for i, t in enumerate(templates):
            self._assign(i, t, 0)

    def _assign(self, i: int, t: Template, gait: int) -> None:
        rows = saytap_to_menagerie(t.pattern)  # the one SayTap -> Menagerie conversion of templates
        self.pattern[i, :, : t.T] = rows
        self.T[i] = t.T
        self.phase[i] = 0
        self.gait[i] = gait
        self.cmd_vx[i] = t.velocity
        self.since_resample[i] = 0

    def _resample(self, idx: np.ndarray) -> None:
        """New pattern and velocity for robots idx, keeping the families balanced (App. C.2)."""
        if self.fixed is not None:
            for i in idx:
                self._assign(int(i), self.fixed[int(i)], 0)
            return
        others = np.setdiff1d(np.arange(self.N), idx)
        counts = np.bincount(self.gait[others], minlength=len(self.families)).astype(float)
        for i in self.rng.permutation(idx):
            load = counts / self._family_weights  # equal weights: the fewest robots, as before
            least = np.flatnonzero(load == load.min())
            g = int(self.rng.choice(least))
            counts[g] += 1
            mined = self._mined.get(self.families[g]) if self._mined_share else None
            if mined and self.rng.random() < self._mined_share:
                t = mined[int(self.rng.integers(len(mined)))]
            else:
                t = wide.draw(self.cfg.distribution, self.families[g], self.rng)
            self._assign(int(i), t, g)

    def mix_in(self, pool: dict[str, list[Template]], share: float) -> None:
        """From the next resample on, a robot whose drawn family has templates in ``pool`` gets one of
        them (uniformly) with probability ``share``, a fresh draw otherwise: the families keep their
        balance, and a family the pool lacks is drawn as before (``sim/train/mining.py``'s hard draws).
        No effect in evaluation (fixed templates)."""
        unknown = sorted(set(pool) - set(self.families))
        if unknown:
            raise ValueError(f"mix_in: no family {', '.join(unknown)} in the {self.cfg.distribution} distribution; "
                             f"choose from {', '.join(self.families)}")
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"mix_in: share must be in [0, 1], got {share!r}")
        self._mined = {f: list(ts) for f, ts in pool.items() if ts}
        self._mined_share = float(share)

    def _reset_rngs(self, idx: np.ndarray, *stream: int):
        """Initial-state noise (and, with ``stream`` 2, push schedules): one generator in training; per
        template in evaluation, so that a template's rollout does not depend on which other templates
        share its batch."""
        if self.fixed is None:
            return [self.rng] * len(idx)
        return [np.random.default_rng([self.cfg.seed, _template_seed(self.fixed[int(i)]), *stream]) for i in idx]

    @property
    def latency(self) -> np.ndarray:
        """(N,) each robot's actuation latency in physics substeps (privileged: a teacher may read it)."""
        return self._latency[self.model_idx]

    def reset(self, idx: np.ndarray) -> None:
        if len(idx) == 0:
            return
        st = np.tile(self._home, (len(idx), 1))
        for row, rng in zip(st, self._reset_rngs(idx)):
            row[1 + 7: 1 + self.nq] += rng.uniform(-0.05, 0.05, 12)
            row[1 + self.nq: 1 + self.nq + 6] = rng.uniform(-0.1, 0.1, 6)
        self.state[idx] = st
        self.last_action[idx] = 0.0
        self.prev_targets[idx] = self.default
        self.episode_len[idx] = 0
        self.contact[idx] = False
        self._hist_fresh[idx] = True
        if self.cfg.randomize:
            picks = self.rng.integers(0, len(self._gain_models), len(idx))
            for i, p in zip(idx, picks):
                self.models[int(i)] = self._gain_models[int(p)]
                self.model_idx[int(i)] = int(p)
        self._resample(idx)
        if self.pushes is not None:
            self.pushes.reset(idx, self._reset_rngs(idx, 2))

    # -- observation --------------------------------------------------------------------------
    def _kinematics(self):
        qpos = self.state[:, 1:1 + self.nq]
        qvel = self.state[:, 1 + self.nq:1 + self.nq + self.nv]
        quat = qpos[:, 3:7]
        v_base = quat_rotate_inv(quat, qvel[:, 0:3])
        w_base = qvel[:, 3:6]  # free-joint angular velocity is already in the body frame
        g_base = quat_rotate_inv(quat, np.tile([0.0, 0.0, -1.0], (self.N, 1)))
        return qpos, qvel, v_base, w_base, g_base

    def desired_window(self) -> np.ndarray:
        """(N, L, 4) desired contacts of steps t+1..t+L (L = ``look_ahead``, the paper's 5), cyclic, Menagerie order."""
        la = self.obs_opts.look_ahead
        idx = (self.phase[:, None] + np.arange(1, la + 1)[None, :]) % self.T[:, None]
        return np.take_along_axis(self.pattern, idx[:, None, :], axis=2).transpose(0, 2, 1)

    def phase_features(self) -> np.ndarray:
        """(N, 2) sin and cos of 2 pi (t mod T) / T: where the robot is in its template's cycle."""
        angle = 2.0 * np.pi * (self.phase % self.T) / self.T
        return np.stack([np.sin(angle), np.cos(angle)], axis=1)

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        qpos, qvel, v_base, w_base, g_base = self._kinematics()
        s = OBS_SCALES
        cmd = np.stack([self.cmd_vx * s["command"], np.zeros(self.N), np.zeros(self.N)], axis=1)
        parts = [w_base * s["ang_vel"], g_base, cmd, qpos[:, 7:] - self.default, qvel[:, 6:] * s["joint_vel"],
                 self.last_action, self.desired_window().reshape(self.N, 4 * self.obs_opts.look_ahead)]
        if self.obs_opts.phase_input:
            parts.append(self.phase_features())
        clean = np.concatenate(parts, axis=1)
        obs = clean
        if self.cfg.noise_level > 0:
            obs = clean + self.rng.uniform(-1, 1, clean.shape) * self._noise[:clean.shape[1]] * self.cfg.noise_level
        if self.obs_opts.obs_history:
            self._proprio = obs[:, PROPRIO].copy()
            fresh = self._hist_fresh
            self._hist[fresh] = self._proprio[fresh, None, :]  # a new episode has no past: repeat its first values
            self._hist_fresh[:] = False
            past = self._hist.reshape(self.N, -1)
            obs, clean = np.concatenate([obs, past], axis=1), np.concatenate([clean, past], axis=1)
        critic = np.concatenate([clean, v_base * s["critic_lin_vel"]], axis=1)
        if self._privileged is not None:
            critic = np.concatenate([critic, self._privileged(self.model_idx, self.contact, qpos)], axis=1)
        return obs.astype(np.float32), critic.astype(np.float32)

    # -- stepping -----------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        cfg = self.cfg
        actions = np.clip(np.asarray(actions, dtype=float), -100.0, 100.0)
        if self.obs_opts.obs_history:  # the observation the actions answered becomes the most recent past
            self._hist = np.roll(self._hist, 1, axis=1)
            self._hist[:, 0] = self._proprio
        targets = self.default + cfg.action_scale * actions
        # Latency: the first L substeps of this control step still hold the previous target.
        held = np.arange(cfg.substeps)[None, :] < self._latency[self.model_idx][:, None]
        control = np.where(held[:, :, None], self.prev_targets[:, None, :], targets[:, None, :])
        self.prev_targets = targets
        if self.pushes is not None:
            kicks = self.pushes.kicks(self._pushed[self.model_idx])
            self.state[:, 1 + self.nq: 1 + self.nq + 2] += kicks  # free joint: world-frame linear velocity
        states = np.empty((self.N, cfg.substeps, self.nstate))
        sens = np.empty((self.N, cfg.substeps, self.model.nsensordata))
        self._pool.rollout(self.models, self._datas, self.state, control, nstep=cfg.substeps,
                           state=states, sensordata=sens)
        self.state = states[:, -1].copy()
        foot = sens[:, -1, 0:4]
        self.contact = foot > cfg.contact_threshold
        collisions = (sens[:, :, 4:12].max(axis=1) > cfg.collision_threshold).sum(axis=1)
        self.phase += 1
        self.episode_len += 1
        self.since_resample += 1
        desired = self.pattern[np.arange(self.N), :, self.phase % self.T]  # (N, 4): contact wanted now
        qpos, qvel, v_base, w_base, _ = self._kinematics()
        is_bound = self._unstable[self.gait] if self.fixed is None else np.zeros(self.N, dtype=bool)
        t = rewards.terms(v_base, w_base, self.cmd_vx, self.contact, desired, actions, self.last_action, collisions, is_bound)
        if self._feet is not None:
            t["foot_clearance"] = rewards.foot_clearance(self._feet.sole_heights(qpos), desired, cfg.clearance_height)
        reward = rewards.total(t, DT, self._weights, cfg.only_positive_rewards)
        self.last_action = actions
        unstable = ~np.isfinite(self.state).all(axis=1) | (np.abs(qvel) > 1e3).any(axis=1)
        fell = (qpos[:, 2] < cfg.min_height) | unstable
        reward = rewards.with_termination(reward, fell, DT, self._termination)
        if self._low_height:
            t["low_height"] = rewards.low_height(qpos[:, 2], cfg.height_floor, cfg.min_height)
            reward = rewards.with_penalty(reward, t["low_height"], DT, self._low_height)
        timeout = self.episode_len >= cfg.episode_steps
        done = fell | timeout
        info = {"terms": t, "contact": self.contact.copy(), "desired": desired.copy(), "v_base": v_base,
                "fell": fell.copy(), "timeout": timeout & ~fell, "unstable": unstable.copy(), "family": self.gait.copy()}
        reward = np.where(unstable, 0.0, reward)
        done_idx = np.flatnonzero(done)
        self.reset(done_idx)
        resample = np.flatnonzero((self.since_resample >= cfg.resample_steps) & ~done)
        if len(resample):
            self._resample(resample)
        obs, critic = self.observe()
        return obs, critic, reward.astype(np.float32), done, info

    def contacts_saytap(self) -> np.ndarray:
        """Realized contacts (N, 4) converted back to SayTap order FL, FR, RL, RR."""
        return self.contact[:, list(MENAGERIE_TO_SAYTAP)]
