"""``saytap-eval distill`` and ``finetune``: arguments in, :func:`saytap_eval.sim.train.distill.distill`
and :func:`saytap_eval.sim.train.finetune.finetune` out (issue 20)."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from saytap_eval.errors import EXIT_OK, UsageError, number, require
from saytap_eval.sim.a1 import SUBSTEPS
from saytap_eval.sim.config import MAX_HEIGHT_FLOOR, MAX_LOW_HEIGHT, MAX_TERMINATION
from saytap_eval.sim.controllers.mpc.params import HOLD_POSITIONS
from saytap_eval.sim.dynamics import MAX_FRICTION_POWER
from saytap_eval.sim.obs import MAX_HISTORY, MAX_LOOK_AHEAD
from saytap_eval.sim.train.distill import SCREENS, default_config, distill
from saytap_eval.sim.train.mining import MAX_DRAWS, POOLS
from saytap_eval.sim.train.teacher import ROBOT


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    d = default_config()
    p = sub.add_parser("distill", help="teach a learned controller from the reference MPC (behaviour cloning + DAgger)")
    p.add_argument("--out", default="runs/distill", help="the run folder (checkpoint, data, progress.csv, policy.pt)")
    p.add_argument("--resume", action="store_true",
                   help="continue OUT after its last finished round (same settings; a longer --betas adds rounds)")
    p.add_argument("--betas", default=",".join(f"{b:g}" for b in d.betas), metavar="B0,B1,...",
                   help="teacher share of executed actions per round (1 = behaviour cloning; default "
                   f"{','.join(f'{b:g}' for b in d.betas)}); all 1s is behaviour cloning only")
    p.add_argument("--labels-per-round", type=int, default=d.labels_per_round)
    p.add_argument("--epochs", type=int, default=d.epochs, help="passes over the aggregated data after each round")
    p.add_argument("--workers", type=int, default=d.workers, help="collection processes (default 2: the 2-core budget)")
    p.add_argument("--envs", type=int, default=d.sim.num_envs, help="robots per worker")
    p.add_argument("--look-ahead", type=int, default=d.sim.look_ahead,
                   help=f"steps of the schedule the student sees (1-{MAX_LOOK_AHEAD}; default {d.sim.look_ahead})")
    p.add_argument("--no-phase-input", action="store_true", help="the student does not see the cycle phase")
    p.add_argument("--history", type=int, default=d.sim.obs_history, metavar="H",
                   help=f"previous steps of proprioception the student sees (0-{MAX_HISTORY}; default {d.sim.obs_history})")
    p.add_argument("--init-from", default=None, metavar="POLICY_PT",
                   help="start from this student's weights (new inputs at zero weight)")
    p.add_argument("--drop-before-fall", type=int, default=d.drop_before_fall, metavar="STEPS",
                   help=f"control steps of labels dropped before each fall (default {d.drop_before_fall}; 0 keeps all)")
    p.add_argument("--data-from", default=None, metavar="RUN",
                   help="another distill folder whose labels join this run's data set (same observation)")
    p.add_argument("--episode-steps", type=int, default=d.sim.episode_steps, metavar="STEPS",
                   help=f"control steps before a robot gets a new template and starts again from standing "
                        f"(default {d.sim.episode_steps}: 8 s; fewer give more starts per label budget)")
    p.add_argument("--max-latency", type=int, default=d.sim.randomization.max_latency_substeps, metavar="SUBSTEPS",
                   help="randomized actuation latency up to this many 5 ms substeps (0-4; default "
                   f"{d.sim.randomization.max_latency_substeps}); the teacher models it only with --teacher-latency")
    p.add_argument("--friction-power", type=float, default=d.sim.randomization.friction_power, metavar="P",
                   help="draw the randomized floors' friction as lo + (hi - lo) * u ** P (default "
                        f"{d.sim.randomization.friction_power:g}: uniform; 2: a third at or below the slippery preset's 0.4)")
    p.add_argument("--family-boost", action="append", default=[], metavar="FAMILY=X",
                   help="multiply this family's share of the drawn templates by X (repeatable; e.g. BOUND=3 "
                        "for more bounds; the wide families: saytap_eval/sim/patterns.py)")
    p.add_argument("--teacher-friction", type=float, default=None, metavar="MU",
                   help="the teacher's friction coefficient on every floor (default: 0.75 x the true one)")
    p.add_argument("--teacher-latency", default=str(d.teacher_latency), metavar="robot|L",
                   help="delay compensation: the teacher solves where this much actuation latency leaves the "
                        "robot: 'robot' (each robot's own), or L substeps on every robot (labels that do not "
                        f"depend on the robot's own latency); default {d.teacher_latency}: the current state")
    p.add_argument("--teacher-fit", action=argparse.BooleanOptionalAction, default=d.teacher_fit,
                   help="fit each step's target to the four the reference sets over it, predicted on the "
                        "teacher's copy of the robot (default); --no-teacher-fit: the target for the step's "
                        "first substep, the labels before 2026-12-21")
    screen = p.add_mutually_exclusive_group()
    screen.add_argument("--teacher-screen", choices=SCREENS, default=d.teacher_screen,
                        help="the teacher first walks each episode's template alone on the nominal robot; where "
                             "it falls, it labels the episode standing still ('stand': the student learns to "
                             "decline what its teacher cannot walk) or its labels are dropped ('drop': the "
                             f"student is taught neither the fall nor a stand there); default {d.teacher_screen}")
    screen.add_argument("--teacher-decline", dest="teacher_screen", action="store_const", const="stand",
                        help="--teacher-screen stand")
    screen.add_argument("--teacher-abstain", dest="teacher_screen", action="store_const", const="drop",
                        help="--teacher-screen drop")
    p.add_argument("--mine-share", type=float, default=d.mine_share, metavar="S",
                   help="hard draws: before each round with a student, walk --mine-draws training draws with it; "
                        "a new episode gets one it fell on, of its family, with probability S (default 0: none)")
    p.add_argument("--mine-draws", type=int, default=d.mine_draws, metavar="N",
                   help=f"the draws each round's hard-draw screen walks (default {d.mine_draws})")
    p.add_argument("--mine-pool", choices=POOLS, default=d.mine_pool,
                   help="what that screen walks: the training distribution's draws, or stress draws (contact "
                        f"plans no gait generator draws: one stance arc per foot of any length; default {d.mine_pool})")
    p.add_argument("--teacher-position", choices=HOLD_POSITIONS, default=d.teacher_position,
                   help="the teacher's position hold: 'always' (the reference's: the xy reference integrates the "
                        "command, leashed to 0.1 m, so velocity errors are corrected), 'never' (velocity "
                        f"tracking only), 'standing' (only templates with velocity 0); default {d.teacher_position}")
    p.add_argument("--teacher-set", action="append", default=[], metavar="FIELD=VALUE",
                   help="set a field of the teacher's MPCParams (repeatable; e.g. srb.horizon=24; default "
                        f"{', '.join(f'{k}={v}' for k, v in d.teacher_set)}; the reference's are narrow_long=0.95, "
                        "max_flight=8; "
                        "saytap_eval/sim/controllers/mpc/params.py; bench/mpc_params.py measures one on the reference)")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--torch-threads", type=int, default=2)
    p.add_argument("--max-minutes", type=float, default=None, help="stop after the first round past this wall time")
    p.set_defaults(fn=cmd_distill)

    from saytap_eval.sim.train.finetune import default_config as ft_default

    f = ft_default()
    q = sub.add_parser("finetune", help="PPO fine-tune of a distilled student that keeps a cloning term")
    q.add_argument("--student", required=True, help="a distill run folder (policy.pt and its data/round_*.npz)")
    q.add_argument("--out", default="runs/finetune", help="the run folder (a train run folder)")
    q.add_argument("--resume", action="store_true", help="continue OUT from its checkpoint")
    q.add_argument("--labels-from", default=None, metavar="RUN",
                   help="a distill run folder whose labels the cloning term uses (default: the student's own)")
    q.add_argument("--iterations", type=int, default=f.iterations)
    q.add_argument("--envs", type=int, default=f.num_envs)
    q.add_argument("--cloning-coef", type=float, default=f.cloning_coef, help="weight of the cloning MSE (0: plain PPO)")
    q.add_argument("--critic-warmup", type=int, default=f.critic_warmup, help="iterations in which only the critic learns")
    q.add_argument("--init-std", type=float, default=f.init_std, help="initial action noise")
    q.add_argument("--termination", type=float, default=f.termination, metavar="W",
                   help="fall penalty: W x dt on the step a robot falls (legged_gym's termination term; "
                        "-100 costs a fall 2, about what the paper's clipped rewards already lose; default 0: none)")
    q.add_argument("--min-height", type=float, default=f.min_height, metavar="M",
                   help="the trunk height (m) below which a robot has fallen in the fine-tune (default: the "
                        "student's, the paper's 0.25, which every evaluation keeps; higher trains a margin)")
    q.add_argument("--low-height", type=float, default=f.low_height, metavar="W",
                   help="low-trunk penalty: W x dt x the trunk's shortfall below --height-floor, 1 at the fall "
                        "height (not the paper's; default 0: none)")
    q.add_argument("--height-floor", type=float, default=f.height_floor, metavar="M",
                   help="the trunk height (m) the low-trunk penalty starts at (default 0.28, the reference's)")
    q.add_argument("--friction-power", type=float, default=f.friction_power, metavar="P",
                   help="the fine-tune's randomized floors draw their friction as lo + (hi - lo) * u ** P "
                        "(default: the student's own, as distill's --friction-power)")
    q.add_argument("--privileged-critic", action=argparse.BooleanOptionalAction, default=f.privileged_critic,
                   help="the critic also sees each robot's dynamics, realized contacts and foot heights (the actor "
                        "is unchanged; default: the student's own, off for a distillation)")
    q.add_argument("--mine-share", type=float, default=f.mine_share, metavar="S",
                   help="hard draws: walk --mine-draws training draws with the student first; a new episode gets "
                        "one it fell on, of its family, with probability S (default 0: none)")
    q.add_argument("--mine-draws", type=int, default=f.mine_draws, metavar="N",
                   help=f"the draws the hard-draw screen walks (default {f.mine_draws})")
    q.add_argument("--mine-pool", choices=POOLS, default=f.mine_pool,
                   help="what the screen walks: the training distribution's draws, or stress draws (templates no "
                        f"gait generator draws: one foot down, long flights, moving stands; default {f.mine_pool})")
    q.add_argument("--family-boost", action="append", default=None, metavar="FAMILY=X",
                   help="the fine-tune's family boosts, as distill's (repeatable; replaces the student's own, "
                        "e.g. BOUND=3 --family-boost TROT=2; default: the student's)")
    q.add_argument("--learning-rate", type=float, default=f.learning_rate)
    q.add_argument("--seed", type=int, default=f.seed)
    q.add_argument("--torch-threads", type=int, default=2)
    q.add_argument("--max-minutes", type=float, default=None, help="stop at the first checkpoint past this wall time")
    q.set_defaults(fn=cmd_finetune)


def parse_betas(text: str) -> tuple[float, ...]:
    try:
        betas = tuple(float(b) for b in text.split(","))
    except ValueError:
        raise UsageError(f"--betas: comma-separated shares in [0, 1], got {text!r}") from None
    for b in betas:
        number(b, "--betas", 0, 1)
    return betas


def parse_boost(items: list[str]) -> tuple[tuple[str, float], ...]:
    """``--family-boost FAMILY=X`` options as ``SimConfig.family_boost`` pairs (the names upper-cased)."""
    out = []
    for item in items:
        family, _, factor = item.partition("=")
        try:
            value = float(factor)  # "BOUND" alone leaves it empty
        except ValueError:
            value = None
        if value is None or not family.strip():
            raise UsageError(f"--family-boost: FAMILY=FACTOR, e.g. BOUND=3, got {item!r}")
        out.append((family.strip().upper(), value))
    return tuple(out)


def parse_latency(text: str) -> int | str:
    """``--teacher-latency``: ``robot`` or a whole number of substeps 0..SUBSTEPS."""
    if text == ROBOT:
        return ROBOT
    try:
        value = int(text)
    except ValueError:
        raise UsageError(f"--teacher-latency: {ROBOT!r} or a number of substeps 0-{SUBSTEPS}, got {text!r}") from None
    number(value, "--teacher-latency", 0, SUBSTEPS, integer=True)
    return value


def parse_teacher_set(items: list[str], defaults=()) -> tuple[tuple[str, object], ...]:
    """``--teacher-set FIELD=VALUE`` options over ``defaults`` as ``DistillConfig.teacher_set`` pairs
    (checked there): an option replaces a default field of the same name and keeps the others."""
    from saytap_eval.sim.controllers.mpc.params import parse_fields

    try:
        return tuple({**dict(defaults), **parse_fields(items)}.items())
    except ValueError as exc:
        raise UsageError(f"--teacher-set: {exc} (e.g. narrow_long=0.95)") from None


def cmd_distill(args: argparse.Namespace) -> int:
    require("torch", "train", "saytap-eval distill")
    number(args.labels_per_round, "--labels-per-round", 1, 10**8, integer=True)
    number(args.epochs, "--epochs", 0, 10**4, integer=True)
    number(args.workers, "--workers", 1, 64, integer=True)
    number(args.envs, "--envs", 1, 4096, integer=True)
    number(args.look_ahead, "--look-ahead", 1, MAX_LOOK_AHEAD, integer=True)
    number(args.torch_threads, "--torch-threads", 1, 256, integer=True)
    number(args.history, "--history", 0, MAX_HISTORY, integer=True)
    number(args.drop_before_fall, "--drop-before-fall", 0, 10**4, integer=True)
    number(args.max_latency, "--max-latency", 0, SUBSTEPS, integer=True)
    number(args.episode_steps, "--episode-steps", 10, 10**5, integer=True)
    number(args.friction_power, "--friction-power", 0, MAX_FRICTION_POWER, lo_open=True)
    number(args.mine_share, "--mine-share", 0, 1)
    number(args.mine_draws, "--mine-draws", 1, MAX_DRAWS, integer=True)
    if args.max_minutes is not None:
        number(args.max_minutes, "--max-minutes", 0, 10**6, lo_open=True)
    if args.teacher_friction is not None:
        number(args.teacher_friction, "--teacher-friction", 0, 2, lo_open=True)
    latency = parse_latency(args.teacher_latency)
    if args.init_from is not None and not Path(args.init_from).is_file():
        raise UsageError(f"--init-from: no such file: {args.init_from}")
    if args.data_from is not None and not Path(args.data_from).is_dir():
        raise UsageError(f"--data-from: no such folder: {args.data_from}")
    d = default_config()
    sim = replace(d.sim, num_envs=args.envs, look_ahead=args.look_ahead, phase_input=not args.no_phase_input,
                  obs_history=args.history, episode_steps=args.episode_steps,
                  randomization=replace(d.sim.randomization, max_latency_substeps=args.max_latency,
                                        friction_power=args.friction_power))
    try:
        sim = replace(sim, family_boost=parse_boost(args.family_boost))
        cfg = replace(d, sim=sim, betas=parse_betas(args.betas), labels_per_round=args.labels_per_round,
                      epochs=args.epochs, workers=args.workers, seed=args.seed, init_from=args.init_from,
                      drop_before_fall=args.drop_before_fall, data_from=args.data_from,
                      teacher_mu=args.teacher_friction, teacher_latency=latency,
                      teacher_position=args.teacher_position, teacher_fit=args.teacher_fit,
                      teacher_screen=args.teacher_screen,
                      mine_share=args.mine_share, mine_draws=args.mine_draws, mine_pool=args.mine_pool,
                      teacher_set=parse_teacher_set(args.teacher_set, d.teacher_set))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    distill(Path(args.out), cfg, resume=args.resume, torch_threads=args.torch_threads,
            say=lambda msg: print(msg, flush=True), max_minutes=args.max_minutes)
    return EXIT_OK


def cmd_finetune(args: argparse.Namespace) -> int:
    require("rsl_rl", "train", "saytap-eval finetune")
    from saytap_eval.sim.train.finetune import MIN_HEIGHTS, finetune
    from saytap_eval.sim.train.finetune import default_config as ft_default

    number(args.iterations, "--iterations", 1, 10**7, integer=True)
    number(args.envs, "--envs", 1, 65536, integer=True)
    number(args.cloning_coef, "--cloning-coef", 0, 10**6)
    number(args.critic_warmup, "--critic-warmup", 0, 10**7, integer=True)
    number(args.init_std, "--init-std", 0, 10, lo_open=True)
    number(args.learning_rate, "--learning-rate", 0, 1, lo_open=True)
    number(args.termination, "--termination", -MAX_TERMINATION, 0)
    if args.min_height is not None:
        number(args.min_height, "--min-height", *MIN_HEIGHTS)
    number(args.low_height, "--low-height", -MAX_LOW_HEIGHT, 0)
    if args.height_floor is not None:
        number(args.height_floor, "--height-floor", MIN_HEIGHTS[0], MAX_HEIGHT_FLOOR, lo_open=True)
    if args.friction_power is not None:
        number(args.friction_power, "--friction-power", 0, MAX_FRICTION_POWER, lo_open=True)
    number(args.mine_share, "--mine-share", 0, 1)
    number(args.mine_draws, "--mine-draws", 1, MAX_DRAWS, integer=True)
    number(args.torch_threads, "--torch-threads", 1, 256, integer=True)
    if args.max_minutes is not None:
        number(args.max_minutes, "--max-minutes", 0, 10**6, lo_open=True)
    if args.labels_from is not None and not Path(args.labels_from).is_dir():
        raise UsageError(f"--labels-from: no such folder {args.labels_from}")
    if not (Path(args.student) / "policy.pt").is_file():
        raise UsageError(f"--student: no policy.pt in {args.student}")
    cfg = replace(ft_default(), iterations=args.iterations, num_envs=args.envs, cloning_coef=args.cloning_coef,
                  critic_warmup=args.critic_warmup, init_std=args.init_std, learning_rate=args.learning_rate,
                  termination=args.termination, min_height=args.min_height, low_height=args.low_height,
                  height_floor=args.height_floor, friction_power=args.friction_power,
                  privileged_critic=args.privileged_critic, mine_share=args.mine_share, mine_draws=args.mine_draws,
                  mine_pool=args.mine_pool, seed=args.seed,
                  family_boost=None if args.family_boost is None else parse_boost(args.family_boost))
    finetune(Path(args.out), Path(args.student), cfg, resume=args.resume, torch_threads=args.torch_threads,
             say=lambda msg: print(msg, flush=True), max_minutes=args.max_minutes,
             labels_from=Path(args.labels_from) if args.labels_from else None)
    return EXIT_OK
