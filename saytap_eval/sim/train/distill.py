"""Distil the reference MPC into a learned controller: behaviour cloning, then DAgger (issue 20).

Round 0 is behaviour cloning: the teacher (``teacher.MPCTeacher``, the MPC's joint targets held for
a control step) drives every robot and labels each state. In each later round the robots execute a
mixture, per robot and step the teacher's action with probability ``beta`` and the current
student's otherwise; the teacher labels every visited state, the data set grows (Ross et al. 2011),
and the student is refitted on all of it. The student is the shipped controllers' MLP used through
the same double pass (``controllers.policy.double_pass``), so ``MLPPolicy`` loads its ``policy.pt``.

The student sees only its observation (noisy, the environment's ``noise_level``): the look-ahead
window of the schedule and the cycle phase (``DistillConfig.sim``); the teacher reads the true
state and the model's parameters. Robots run the ``wide`` distribution with dynamics randomization
and pushes, one template per episode (an episode of ``episode_steps``; a fall ends it early).

Resumable: every finished round leaves ``data/round_<r>.npz`` and ``checkpoint.pt`` (student and
optimizer) in the output folder; ``--resume`` continues with the next round under the same config.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.a1 import CONTROL_DT
from saytap_eval.sim.config import SimConfig
from saytap_eval.sim.patterns import family_weights
from saytap_eval.sim.train import mining
from saytap_eval.sim.train.fitting import fit, quick_eval
from saytap_eval.sim.train.labels import DROP_BEFORE_FALL, borrowed_labels, collect_round, read_labels
from saytap_eval.sim.train.ppo import plain_dict
from saytap_eval.sim.train.teacher import ROBOT, SCREENS, TeacherSettings, check_latency

CONFIG_FILE = "distill.json"
TEACHER_SET = (("narrow_long", 0.95), ("max_flight", 8))
"""``DistillConfig.teacher_set``'s default: the fields of ``params.DEFAULTS_BEFORE``, stated (see
``upgrade``) at the reference's values of 2026-12-21, so that a later reference default cannot change
what the teacher is (measured for the teacher: bench/RESULTS.md)."""


def _student_sim() -> SimConfig:
    return SimConfig(num_envs=32, nthread=1, distribution="wide", dynamics_randomization=True, paper_share=0.4,
                     look_ahead=16, phase_input=True, episode_steps=400, resample_steps=10**9)


@dataclass(frozen=True)
class DistillConfig:
    """A distillation run.

    Attributes:
        sim: each worker's environment (the student's observation options come from it).
        betas: the teacher's share of executed actions per round; 1.0 is behaviour cloning (round 0).
        labels_per_round: teacher labels collected in each round, over all workers.
        workers: collection processes (each its own environment of ``sim.num_envs`` robots).
        epochs: passes over the aggregated data set after each round.
        batch_size, learning_rate: the student's Adam fit (MSE on actions through the double pass).
        max_label: labels are clipped to +-this (action units; a saturated servo needs about 8).
        hidden: the student's MLP layers (the shipped controllers': 512, 256, 128).
        init_from: a student (``policy.pt``) whose weights start the run: its input columns are placed
            where this run's observation has the same entries (``obs.column_map``), and new ones
            (a history, say) start at zero weight, so round 0's student acts as that one did.
        drop_before_fall: control steps of a robot's labels dropped before each of its falls (states
            taken as past saving). 0 keeps them all: DAgger's corrections where the student fails.
        data_from: another distillation's folder whose labels (all its ``data/round_<r>.npz``) join
            this run's data set before its own rounds, so DAgger continues from that aggregate with
            new settings (its observation must be this run's). They are read, not copied.
        teacher_position, teacher_heading: the teacher's ``MPCParams.hold_position`` and
            ``hold_heading``. The reference walks back to its starting position and heading after
            a push; the student observes neither and could only learn the mean, so by default
            the teacher holds its position only on templates with velocity 0 (stands) and
            tracks the current heading.
        teacher_mu: the friction coefficient of the teacher's force pyramid on every model (None:
            ``friction_margin`` x the model's true friction, which the student cannot observe, so
            it could only learn the labels' mean over the randomized frictions, 0.3-1.25). A value
            at the low end makes the labels the same on every floor: what a robot that cannot
            tell the floor should do.
        teacher_latency: the teacher solves at the state this many substeps of actuation latency
            leave the robot in (``MPCTeacher(latency=...)``: delay compensation): ``"robot"``, each
            robot's own latency (which the student cannot observe; its history shows the effect);
            an integer, the same on every robot (labels independent of it); 0, the current state.
        teacher_set: (field, value) pairs set on the teacher's ``MPCParams`` after the settings
            above (``params.override``: ``narrow_long``, ``srb.horizon``, ...): a teacher tuned
            apart from the reference (``bench/mpc_params.py`` measures a setting on the reference).
            By default ``narrow_long=0.95`` (chosen 2026-12-21: it halved the reference's falls on
            the wide bounds, and its labels gave a student 5 points more of the wide suite than
            the reference's 0.85 against an exact control; bench/RESULTS.md) and ``max_flight=8``
            (a flight that lands on fewer than four feet cut to 0.16 s, as the reference does; the
            teacher's default since 2026-12-21, with ``teacher_fit``: uncut, the fitted teacher fell
            at the first landing of every bound of the paper's generator, whose templates are about
            a third of the training draws, and its students fell on 44 of the replay's accepted
            trials, with the cut on 24 and 25; bench/RESULTS.md). The fields whose reference default
            changed (``params.DEFAULTS_BEFORE``) are always stored, at the reference's value when not
            given; ``upgrade`` reads a run stored before a change.
        teacher_fit: the teacher's target for a step is fitted to the four the reference sets
            over it (``MPCTeacher(fit=True)``: on the wide suite's long bounds its falls 11 -> 3 of
            30, its students' damped falls about a third of nl95's; bench/RESULTS.md); the default
            since 2026-12-21. False, the target for the step's first substep (the labels before).
        teacher_screen: whether the teacher first walks each episode's template alone on the nominal
            robot for an episode (``MPCTeacher``'s ``screen``), and what it labels where it falls.
            ``"off"`` (the default): no screen, every template labelled as given. ``"stand"``
            (``--teacher-decline``): it labels the episode standing still, so the student learns to
            decline what its teacher cannot walk instead of copying a fall (the teacher falls on 13
            of 60 wide PRONK draws, 10 of them at 1 m/s, and 3 of 60 BOUNDs,
            ``bench/teacher_declines.py``); its student was worse on the card (83% against 87% of the
            wide suite, every wide PRONK missed) and on the replay (18 falls on accepted trials
            against 8; bench/students/README.md, 2026-12-22). ``"drop"`` (``--teacher-abstain``,
            2026-12-25): it labels nothing there, the episode's labels are dropped, so the student is
            pulled neither to a fall nor to a stand (the teacher falls under every initial state on a
            replayed backward pace that v4 walks); its student still fell on that pace and fell more
            on the replay (13 accepted falls against 6; bench/RESULTS.md). Runs stored before
            2026-12-25 hold two booleans, ``teacher_decline`` and ``teacher_abstain``: ``upgrade``
            reads them.
        mine_share: hard draws (``mining.py``): before each round that has a student, it walks
            ``mine_draws`` fresh training draws for an episode on the nominal robot, and a new
            episode of the round gets one of those it fell on, of the family drawn, with this
            probability. 0 (the default): every episode is a fresh draw, as before 2026-12-24.
        mine_draws: the draws each round's screen walks (1600: roughly 80 s, scaled from 200 draws of
            6 s in 7.5 s).
        mine_pool: what the screen walks: ``"training"`` (the run's own distribution, the default) or
            ``"stress"`` (``mining.stress_template``: contact plans no gait generator draws, each
            foot's stance one arc of any length and offset, as ``FinetuneConfig.mine_pool``), so the
            teacher labels the student on contact plans outside the training families, as language
            models write them (2026-12-25: a replayed backward pace with unequal stances per side
            that the fine-tuned students fell on is no training draw).
        seed: seeds the environments (per round and worker) and the student's initialization.
    """

    sim: SimConfig = field(default_factory=_student_sim)
    betas: tuple[float, ...] = (1.0, 0.5, 0.2, 0.0, 0.0, 0.0)
    labels_per_round: int = 120_000
    workers: int = 2
    epochs: int = 8
    batch_size: int = 2048
    learning_rate: float = 1e-3
    max_label: float = 12.0
    hidden: tuple[int, ...] = (512, 256, 128)
    init_from: str | None = None
    drop_before_fall: int = DROP_BEFORE_FALL
    data_from: str | None = None
    teacher_position: str = "standing"
    teacher_heading: bool = False
    teacher_mu: float | None = None
    teacher_latency: int | str = 0
    teacher_set: tuple[tuple[str, object], ...] = TEACHER_SET
    teacher_fit: bool = True
    teacher_screen: str = "off"
    mine_share: float = 0.0
    mine_draws: int = 1600
    mine_pool: str = "training"
    seed: int = 0

    def __post_init__(self):
        if not self.betas or any(not 0.0 <= b <= 1.0 for b in self.betas):
            raise ValueError(f"betas must be shares in [0, 1], got {self.betas!r}")
        if not 0 <= self.drop_before_fall <= 10**4:
            raise ValueError(f"drop_before_fall must be 0..10000 control steps, got {self.drop_before_fall!r}")
        if self.teacher_mu is not None and not 0.0 < self.teacher_mu <= 2.0:
            raise ValueError(f"teacher_mu must be a friction coefficient in (0, 2], got {self.teacher_mu!r}")
        check_latency(self.teacher_latency)
        if self.teacher_screen not in SCREENS:
            raise ValueError(f"teacher_screen must be one of {', '.join(SCREENS)} (no screen, stand on what the "
                             f"teacher falls on, or drop its labels), got {self.teacher_screen!r}")
        mining.check(self.mine_share, self.mine_draws, self.mine_pool)
        from saytap_eval.sim.controllers.mpc.params import stating_defaults

        # the fields whose reference default changed are always stated: a stored run keeps its meaning
        object.__setattr__(self, "teacher_set", stating_defaults(self.teacher_set))
        try:  # an unknown field or a value of the wrong kind, before any work
            self.teacher.params()
        except ValueError as exc:
            raise ValueError(f"teacher_set: {exc}") from None
        family_weights(self.sim.distribution, self.sim.paper_share, self.sim.family_boost)  # a bad boost: ValueError
        if self.labels_per_round < self.workers * self.sim.num_envs:
            raise ValueError("labels_per_round is smaller than one step of every worker's robots")

    @property
    def teacher(self) -> TeacherSettings:
        """The ``teacher_*`` fields as one ``TeacherSettings`` (what the label workers get)."""
        screen_s = self.sim.episode_steps * CONTROL_DT if self.teacher_screen != "off" else 0.0  # one episode
        return TeacherSettings(self.teacher_position, self.teacher_heading, self.teacher_mu, self.teacher_latency,
                               tuple(self.teacher_set), self.teacher_fit, self.teacher_screen, screen_s)


def default_config() -> DistillConfig:
    return DistillConfig()


# -- the run ------------------------------------------------------------------------------------
def _save_student(mlp, path: Path, meta: dict) -> None:
    import torch

    tmp = path.with_suffix(".tmp")
    torch.save({"mlp": {k: v.detach().cpu() for k, v in mlp.state_dict().items()}, "hidden": list(meta["hidden"]),
                "meta": meta}, tmp)
    os.replace(tmp, path)


def _screen(mlp, cfg: DistillConfig, out: Path, r: int, say) -> dict:
    """Round ``r``'s hard draws: ``mining.screen`` of the current student (written to a scratch file
    for the rollout, then removed), on draws seeded by the run's seed and the round."""
    path = out / "screen.pt"
    _save_student(mlp, path, {"hidden": list(cfg.hidden), "config": asdict(cfg.sim)})
    try:
        pool = mining.screen(path, cfg.sim, cfg.mine_draws, seed=cfg.seed * 1000 + r, pool=cfg.mine_pool)
    finally:
        path.unlink(missing_ok=True)
    say(f"round {r}: {mining.said(pool, cfg.mine_draws, cfg.mine_pool)}")
    return pool


def _lock(out: Path) -> None:
    """Refuse a folder another live distillation is writing (its pid in ``out/.lock``); else take it."""
    lock = out / ".lock"
    try:
        pid = int(lock.read_text().strip())
    except (OSError, ValueError):
        pid = None
    if pid is not None and pid != os.getpid():
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            pass
        except PermissionError:
            raise UsageError(f"{out} is in use by process {pid}") from None
        else:
            raise UsageError(f"{out} is in use by process {pid} (another distill); wait for it or stop it")
    lock.write_text(f"{os.getpid()}\n")


def start_from(mlp, path: Path, dst, hidden) -> str:
    """Load the student at ``path`` into ``mlp`` (observation ``dst``), its first layer's columns mapped.

    Returns what was adapted ("" when the observations match): inputs only the source sees are
    dropped, inputs only this run sees start at zero weight.
    """
    from saytap_eval.sim.controllers.policy import load_weights, policy_obs
    from saytap_eval.sim.obs import column_map
    from saytap_eval.sim.train.warm_start import remap_columns

    blob = load_weights(path)
    if list(blob.get("hidden", [])) != list(hidden):
        raise UsageError(f"--init-from {path}: its layers are {blob.get('hidden')}, this run's {list(hidden)}")
    src = policy_obs(path, blob.get("meta", {}), blob["mlp"])
    state = dict(blob["mlp"])
    state["0.weight"] = remap_columns(state["0.weight"], column_map(src, dst))
    mlp.load_state_dict(state)
    if src == dst:
        return ""
    lost = [f for f in ("look_ahead", "obs_history") if getattr(src, f) > getattr(dst, f)]
    lost += ["phase_input"] if src.phase_input and not dst.phase_input else []
    return (f"; its observation, {src.describe()}, adapted to this run's, {dst.describe()}"
            + (f" (DROPS what it saw of {', '.join(lost)}: give the same options to keep them)" if lost else ""))


def upgrade(stored: dict) -> dict:
    """A stored config in this version's fields. Runs of 2026-12-20 kept the teacher's latency in two
    fields, ``teacher_latency_aware`` (each robot's own) and ``teacher_assumed_latency`` (L on every
    robot); runs before 2026-12-21 have no ``teacher_set``: their teacher had the reference's params;
    a ``teacher_set`` without a field of ``params.DEFAULTS_BEFORE`` is older than that field's new
    default and had the value before (``max_flight`` 0, flights uncut; ``narrow_long`` 0.85); runs
    before ``teacher_fit`` (2026-12-21) held the first substep's target (False); runs before
    ``teacher_screen`` (2026-12-25) hold it as ``teacher_decline`` (``"stand"``) and
    ``teacher_abstain`` (``"drop"``), each false when absent."""
    from saytap_eval.sim.controllers.mpc.params import as_stored

    old = ("teacher_latency_aware", "teacher_assumed_latency", "teacher_decline", "teacher_abstain")
    out = {k: v for k, v in stored.items() if k not in old}
    if "teacher_screen" not in stored:
        out["teacher_screen"] = ("drop" if stored.get("teacher_abstain")
                                 else "stand" if stored.get("teacher_decline") else "off")
    out["teacher_set"] = as_stored(out.get("teacher_set"))
    out.setdefault("teacher_fit", False)
    if "teacher_latency_aware" in stored or "teacher_assumed_latency" in stored:
        assumed = stored.get("teacher_assumed_latency")
        out["teacher_latency"] = (assumed if assumed is not None
                                  else (ROBOT if stored.get("teacher_latency_aware") else 0))
    return out


def extends(stored: dict, now: dict) -> bool:
    """Whether a run stored with ``stored`` settings may continue under ``now``: the same settings,
    except that ``now``'s betas may add rounds after the stored ones (more DAgger rounds). A field the
    stored run lacks is older than its option, so that run had the option's default (``upgrade``
    says where not); ``teacher_set`` compares by the controller it builds."""
    from saytap_eval.sim.controllers.mpc.params import changes

    defaults = plain_dict(DistillConfig())
    stored = upgrade(stored)
    stored, now = ({**defaults, **c, "sim": {**defaults["sim"], **c.get("sim", {})}} for c in (stored, now))
    for c in (stored, now):  # the teacher's params as they differ from the reference's (narrow_long=0.85 is none)
        c["teacher_set"] = changes(c.get("teacher_set") or [])
    b0, b1 = list(stored.get("betas", [])), list(now.get("betas", []))
    same = {k: v for k, v in stored.items() if k != "betas"} == {k: v for k, v in now.items() if k != "betas"}
    return same and b1[:len(b0)] == b0


def distill(out: Path, cfg: DistillConfig | None = None, resume: bool = False, torch_threads: int = 2, say=print,
            max_minutes: float | None = None, eval_seconds: float = 5.0, eval_per_family: int = 4) -> list[dict]:
    """Run (or continue) a distillation in ``out``; returns the progress rows of this call's rounds.

    After each round the student is saved (``policy.pt``, loadable by ``MLPPolicy``; a copy per round
    in ``rounds/``) and measured on ``eval_per_family`` fixed draws of every wide family for
    ``eval_seconds`` (the learning curve in ``progress.csv``; the card measures the final one).
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import torch

    from saytap_eval.sim.controllers.policy import build_mlp, safe_torch_load

    cfg = cfg or default_config()
    borrowed_obs, borrowed_act = borrowed_labels(cfg)  # refused before the folder is touched
    out.mkdir(parents=True, exist_ok=True)
    stored = out / CONFIG_FILE
    ckpt, progress = out / "checkpoint.pt", out / "progress.csv"
    if resume and stored.exists():
        if not extends(json.loads(stored.read_text()), plain_dict(cfg)):
            raise UsageError(f"cannot resume {out}: its {CONFIG_FILE} differs from this run's settings; "
                             "give the same options (--betas may add rounds after the stored ones), "
                             "or distil into another --out")
    elif stored.exists() or ckpt.exists():
        raise UsageError(f"{out} holds a distillation already: --resume it, or choose another --out")
    _lock(out)
    stored.write_text(json.dumps(plain_dict(cfg), indent=2) + "\n")
    (out / "data").mkdir(exist_ok=True)
    torch.set_num_threads(torch_threads)
    torch.manual_seed(cfg.seed)
    mlp = build_mlp(in_dim=cfg.sim.obs.dim, hidden=cfg.hidden)
    optim = torch.optim.Adam(mlp.parameters(), lr=cfg.learning_rate)
    first, wall_before = 0, 0.0
    resumed = bool(resume and ckpt.exists())
    if cfg.init_from and not resumed:
        adapted = start_from(mlp, Path(cfg.init_from), cfg.sim.obs.actor, cfg.hidden)
        say(f"started from {cfg.init_from}{adapted}")
    if resumed:
        state = safe_torch_load(ckpt, "a distillation checkpoint")
        mlp.load_state_dict(state["mlp"])
        optim.load_state_dict(state["optim"])
        first, wall_before = int(state["round"]) + 1, float(state["wall_s"])
        say(f"resumed {out} after round {first - 1}")
    rng = np.random.default_rng([cfg.seed, 3])
    # the aggregated data set: borrowed and earlier rounds read once, later ones kept from collection
    obs_parts, act_parts = borrowed_obs, borrowed_act
    borrowed = int(sum(len(o) for o in obs_parts))
    if borrowed:
        say(f"{borrowed} labels from {cfg.data_from}")
    before = json.loads((out / "meta.json").read_text()).get("labels_borrowed", 0) if resumed else borrowed
    if before != borrowed:
        raise UsageError(f"cannot resume {out}: it started with {before} labels from {cfg.data_from}, "
                         f"which now holds {borrowed}")
    own_obs, own_act = read_labels(out, first)
    obs_parts += own_obs
    act_parts += own_act
    start, rows = time.time(), []
    fields = None
    for r in range(first, len(cfg.betas)):
        t0 = time.time()
        # round 0 of a fresh run has no student yet; a warm-started run's round 0 has one
        fresh = r == 0 and not cfg.init_from
        student = None if fresh else {k: v.detach().numpy().copy() for k, v in mlp.state_dict().items()}
        mined = _screen(mlp, cfg, out, r, say) if cfg.mine_share and student is not None else None
        got = collect_round(cfg, r, student, mined)
        np.savez(out / "data" / f"round_{r}.npz", obs=got["obs"], act=got["act"], beta=cfg.betas[r])
        obs_parts.append(got["obs"])
        act_parts.append(got["act"])
        obs, act = np.concatenate(obs_parts), np.concatenate(act_parts)
        t1 = time.time()
        loss = fit(mlp, optim, obs, act, cfg, rng)
        t2 = time.time()
        wall = wall_before + time.time() - start
        meta = {"trainer": "distill (behaviour cloning + DAgger from the mpc reference)", "rounds": r + 1,
                "labels": int(len(obs)), "labels_borrowed": borrowed,
                "teacher": "mpc (held for a control step, train/teacher.py)",
                "wall_s": round(wall, 1), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
                "torch_threads": torch_threads, "hidden": list(cfg.hidden), "config": asdict(cfg.sim),
                "distill": {k: v for k, v in plain_dict(cfg).items() if k != "sim"}}
        _save_student(mlp, out / "policy.pt", meta)
        (out / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        torch.save({"mlp": mlp.state_dict(), "optim": optim.state_dict(), "round": r, "wall_s": wall},
                   ckpt.with_suffix(".tmp"))
        os.replace(ckpt.with_suffix(".tmp"), ckpt)
        (out / "rounds").mkdir(exist_ok=True)
        shutil.copyfile(out / "policy.pt", out / "rounds" / f"policy_{r}.pt")
        ev = quick_eval(out / "policy.pt", eval_seconds, eval_per_family)
        row = {"round": r, "beta": cfg.betas[r], "labels": int(len(obs)), "rollout_agreement": round(got["agreement"], 4),
               "rollout_falls": got["falls"], "rollout_episodes": got["episodes"], "dropped": got["dropped"],
               "teacher_failures": got["teacher_failures"],
               **({"teacher_screened": got["screened"], "teacher_declined": got["declined"]}
                  if cfg.teacher_screen != "off" else {}),
               **({"mined": sum(len(ts) for ts in (mined or {}).values())} if cfg.mine_share else {}),
               "fit_loss": round(loss, 4), **{k: round(v, 4) for k, v in ev.items()},
               "collect_s": round(t1 - t0, 1), "fit_s": round(t2 - t1, 1), "wall_s": round(wall, 1)}
        fields = fields or list(row)
        new = not progress.exists()
        with open(progress, "a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=fields)
            if new:
                w.writeheader()
            w.writerow(row)
        rows.append(row)
        say(f"round {r} (beta {cfg.betas[r]}): {len(obs)} labels, rollout agreement {got['agreement']:.3f}, "
            f"{got['falls']} falls; fit loss {loss:.4f}; eval agreement {ev['eval_agreement']:.3f}, "
            f"falls {ev['eval_falls']:.2f}; {t1 - t0:.0f}+{t2 - t1:.0f} s")
        if max_minutes is not None and time.time() - start > max_minutes * 60 and r + 1 < len(cfg.betas):
            say(f"stopping after round {r}: wall-time budget of {max_minutes:g} min reached (--resume continues)")
            break
    return rows
