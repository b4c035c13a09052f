"""``saytap-eval simulate``, ``train`` and ``bench-controller``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from saytap_eval.cli.options import MAX_SIM_SECONDS, PLOT_SUFFIXES, check_output_file
from saytap_eval.errors import EXIT_FAIL, EXIT_OK, UsageError, number, require
from saytap_eval.language.commands import get_command
from saytap_eval.language.constants import WINDOW
from saytap_eval.language.interfaces import names
from saytap_eval.language.interfaces.ours import parse
from saytap_eval.language.judge import evaluate
from saytap_eval.language.template import Template, TemplateError
from saytap_eval.report.figures import plot
from saytap_eval.sim.benchmark.run import DEFAULT_SEEDS, benchmark_tables, run_benchmark
from saytap_eval.sim.config import PPOConfig, RewardScales, default_config
from saytap_eval.sim.controllers.names import listing as controller_listing
from saytap_eval.sim.controllers.names import resolve_controller
from saytap_eval.sim.dynamics import NOMINAL, check_dynamics, dynamics_listing
from saytap_eval.sim.obs import MAX_LOOK_AHEAD
from saytap_eval.sim.render.video import SUFFIXES as VIDEO_SUFFIXES
from saytap_eval.sim.rollout import simulate
from saytap_eval.sim.train.ablation import PARSERS
from saytap_eval.sim.train.ppo import train


def add_dynamics_option(p: argparse.ArgumentParser) -> None:
    """``--dynamics NAME`` (default nominal); ``--dynamics list`` prints the presets."""
    p.add_argument("--dynamics", default=NOMINAL, metavar="NAME",
                   help="dynamics preset of the simulated robot (default nominal); `list` shows them")


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="run answers or templates closed-loop with the shipped controller")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--response-file", nargs="+", metavar="PATH",
                     help="raw model answers (format of --interface): files or folders")
    src.add_argument("--template", nargs="+", metavar="PATH",
                     help="template files (4 rows of 0/1: FL, FR, RL, RR, labelled or not) or folders of them")
    p.add_argument("--interface", choices=names(), default="ours")
    p.add_argument("--velocity", type=float, default=None, help="overrides the answer's velocity")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seed", type=int, default=0)
    add_controller_options(p)
    add_dynamics_option(p)
    p.add_argument("--json", action="store_true", help="one JSON line per template, naming its file")
    p.add_argument("--plot", default=None, metavar="PNG", help="Figure 6 view (one template only)")
    p.add_argument("--video", default=None, metavar="FILE",
                   help="render the rollout (one template only): .mp4, .webp or .gif; needs an OpenGL backend "
                        "(MUJOCO_GL: egl, then osmesa)")
    p.set_defaults(fn=cmd_simulate)

    p = sub.add_parser("train", help="train the contact-pattern controller with PPO")
    p.add_argument("--envs", type=int, default=1024)
    p.add_argument("--iterations", type=int, default=1000)
    p.add_argument("--out", default="runs/train")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-minutes", type=float, default=None, help="stop at the first checkpoint past this wall time")
    p.add_argument("--checkpoint-every", type=int, default=25)
    p.add_argument("--distribution", choices=("paper", "wide"), default="wide",
                   help="training patterns: the paper's generator (App. A) or the wide superset (default)")
    p.add_argument("--no-dynamics-randomization", action="store_true",
                   help="train on the nominal model with gain buckets only (the paper's App. D)")
    p.add_argument("--bf16", action="store_true", help="PPO update under CPU bf16 autocast (fp32 master weights)")
    p.add_argument("--entropy-coef", type=float, default=None,
                   help="PPO entropy bonus (default: legged_gym's 0.01; controller v2 was fine-tuned with 0.003)")
    p.add_argument("--init-from", default=None, metavar="CHECKPOINT", help="start a new run from this checkpoint.pt")
    p.add_argument("--look-ahead", type=float, default=None, metavar="N",
                   help=f"steps of desired contacts the controller sees (paper: {WINDOW}; 1-{MAX_LOOK_AHEAD})")
    p.add_argument("--phase-input", action="store_true",
                   help="also observe sin and cos of the template's cycle position (not the paper's)")
    p.add_argument("--privileged-critic", action="store_true",
                   help="the critic also sees dynamics parameters, foot contacts and heights (not the paper's)")
    p.add_argument("--foot-clearance", type=float, default=None, metavar="SCALE",
                   help="weight of a swing-foot height reward (not the paper's; default 0, off)")
    p.add_argument("--clearance-height", type=float, default=None, metavar="M",
                   help="swing-foot sole height that earns the full clearance reward (default 0.08 m)")
    p.add_argument("--paper-share", type=float, default=None, metavar="SHARE",
                   help="with --distribution wide: share of draws from the paper's generator (default: 1/10, "
                   "an equal share)")
    p.add_argument("--reward", action="append", default=None, metavar="TERM=WEIGHT",
                   help="override one of App. B's reward weights, e.g. contact=-2 (repeatable; see config.RewardScales)")
    p.set_defaults(fn=cmd_train)

    p = sub.add_parser("bench-controller", help="contact agreement, kappa, velocity error, drift and falls per gait")
    p.add_argument("--suite", choices=("paper", "wide"), default="paper",
                   help="paper: the generator's gaits and the prompt's examples; wide: see saytap_eval/sim/benchmark/suites.py")
    p.add_argument("--seeds", type=int, default=None, help="initial-state seeds (default: 3 for paper, 1 for wide)")
    p.add_argument("--seconds", type=float, default=10.0)
    add_controller_options(p)
    add_dynamics_option(p)
    p.add_argument("--out", default=None, help="write the tables as markdown here")
    p.add_argument("--csv", default=None, help="write one row per rollout here")
    p.set_defaults(fn=cmd_bench)

    sub.add_parser("controllers", help="list the controllers by name, one line from each card").set_defaults(
        fn=cmd_controllers)


MAX_INPUT_BYTES = 1 << 20
"""A template or an answer is a few hundred bytes; a larger file is not one (and is not read whole)."""


def read_text(path: Path) -> str:
    """A template or answer file as text: exit 2 naming the file when it is too large or not UTF-8."""
    try:
        size = path.stat().st_size
        if size > MAX_INPUT_BYTES:
            raise UsageError(f"{path}: {size} bytes, over the {MAX_INPUT_BYTES} of a template or an answer")
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UsageError(f"{path}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise UsageError(f"{path}: cannot be read ({exc.strerror or exc})") from None


def read_template(path: Path, velocity: float | None):
    text = read_text(path)
    parsed = parse(text)
    try:
        if parsed.ok:
            return Template.from_rows(parsed.fields["rows"], velocity if velocity is not None else parsed.velocity)
        rows = [ln.strip().split(":")[-1].strip().replace(" ", "") for ln in text.splitlines() if ln.strip()]
        return Template.from_rows(rows, velocity or 0.0)
    except TemplateError as exc:
        raise UsageError(f"{path}: not a template ({exc}); expected 4 rows of 0/1 for FL, FR, RL, RR") from None


def read_answer(path: Path, interface: str, velocity: float | None, seed: int):
    # the command only matters to the checker's verdict, not to reading the template
    ev = evaluate(interface, get_command(1), read_text(path), seed=seed)
    if ev.template is None:
        raise UsageError(f"{path}: the answer could not be read ({ev.reason})")
    return ev.template if velocity is None else Template(ev.template.pattern, velocity)


def expand_paths(items: list[str]) -> list[Path]:
    """Files as given; folders become their visible files, sorted by name."""
    out: list[Path] = []
    for item in items:
        p = Path(item)
        if p.is_dir():
            files = sorted(f for f in p.iterdir() if f.is_file() and not f.name.startswith("."))
            if not files:
                raise UsageError(f"folder {p} holds no files")
            out += files
        elif p.is_file():
            out.append(p)
        else:
            raise UsageError(f"file not found: {p}")
    return out


def add_controller_options(p: argparse.ArgumentParser) -> None:
    """``--controller NAME`` (a registered controller: ``saytap-eval controllers``) or ``--policy FILE``."""
    p.add_argument("--controller", default=None, metavar="NAME",
                   help="controller by name: default, paper, v2, v3, v4, student, mpc (`saytap-eval controllers` lists them)")
    p.add_argument("--policy", default=None, metavar="POLICY_PT",
                   help="learned controller weights file instead of a name (e.g. policy/paper/policy.pt)")


def cmd_controllers(args: argparse.Namespace) -> int:
    print(controller_listing())
    return EXIT_OK


def cmd_simulate(args: argparse.Namespace) -> int:
    if args.dynamics == "list":
        print(dynamics_listing())
        return EXIT_OK
    if not (args.template or args.response_file):
        raise UsageError("give --template or --response-file (files or folders), or --dynamics list")

    number(args.seconds, "--seconds", 0, MAX_SIM_SECONDS, lo_open=True)  # nan or 1e8: exit 2, not MemoryError
    check_output_file(args.plot, "--plot", PLOT_SUFFIXES)  # before minutes of simulation, not after
    dynamics = check_dynamics(args.dynamics)
    paths = expand_paths(args.template or args.response_file)
    if args.plot and len(paths) > 1:
        raise UsageError("--plot draws one template; give a single file")
    check_output_file(args.video, "--video", VIDEO_SUFFIXES)
    if args.video and len(paths) > 1:
        raise UsageError("--video renders one template; give a single file")
    if args.template:
        templates = [read_template(p, args.velocity) for p in paths]
    else:
        templates = [read_answer(p, args.interface, args.velocity, args.seed) for p in paths]

    policy = resolve_controller(args.controller, args.policy)
    try:
        results = simulate(templates, policy, seconds=args.seconds, seed=args.seed, dynamics=dynamics)
    except FileNotFoundError as exc:  # the menagerie preset without MENAGERIE_ROOT
        raise UsageError(str(exc)) from None
    plot_error = None
    if args.plot:
        t = templates[0]
        try:
            plot(results[0], args.plot, title=f"template T={t.T}, command {t.velocity:g} m/s")
        except Exception as exc:  # the result is worth printing even when the figure cannot be drawn
            plot_error = f"{type(exc).__name__}: {str(exc).splitlines()[0][:200] if str(exc) else ''}"
    video_error = None
    if args.video:
        video_error = _video(args, templates[0], policy, results[0], dynamics)
    for path, t, res in zip(paths, templates, results):
        if args.json:
            print(json.dumps(dict(file=str(path), **res.as_dict(), template=t.rows(), velocity=t.velocity)))
        elif len(paths) == 1:
            _print_result(t, res, args.seconds)
        else:
            print(_one_line(path, t, res))
    if plot_error:
        print(f"saytap-eval: warning: the plot {args.plot} could not be written ({plot_error})", file=sys.stderr)
    elif args.plot and not args.json:
        print(f"plot       {args.plot}")
    if video_error:
        print(f"saytap-eval: warning: the video {args.video} could not be written ({video_error})", file=sys.stderr)
    elif args.video and not args.json:
        print(f"video      {args.video}")
    return EXIT_OK if all(r.status == "ok" for r in results) else EXIT_FAIL


def _video(args: argparse.Namespace, template, policy, result, dynamics) -> str | None:
    """Render ``--video``; None when written, else one line saying why not (the numbers still print)."""
    import numpy as np

    from saytap_eval.sim.render.clips import render_rollout

    try:
        out = render_rollout(template, policy, Path(args.video), args.seconds, seed=args.seed, dynamics=dynamics)
    except (RuntimeError, TypeError, OSError) as exc:
        return str(exc).splitlines()[0][:300] if str(exc) else type(exc).__name__
    if out["steps"] != result.steps or not np.array_equal(out["realized"], result.realized):
        return "the re-simulated rollout differs from the measured one; the video was written but is not exact"
    return None


def _f(v, fmt: str = ".3f") -> str:
    return "-" if v is None else format(v, fmt)


def _print_result(t, res, seconds: float) -> None:
    print(f"template   T={t.T}, velocity {t.velocity:g} m/s, {seconds:g} s, dynamics {res.dynamics}")
    fall = f" (fell at {res.fall_time_s:g} s)" if res.fell else ""
    print(f"status     {res.status}{fall}")
    print(f"contact    agreement {res.contact_agreement:.3f} (all feet down would score {res.chance_agreement:.3f}), "
          f"kappa {_f(res.contact_kappa)}")
    print("           " + ", ".join(f"{k} {_f(v)}" for k, v in res.contact_agreement_per_foot.items()))
    print(f"recall     stance {_f(res.stance_recall)}, swing {_f(res.swing_recall)}")
    if res.mean_vx is not None:
        print(f"velocity   mean vx {res.mean_vx:.3f} m/s after 1 s, error {res.vx_error:.3f}")
    print(f"drift      heading {_f(res.heading_drift_deg, '.1f')} deg after 1 s, sideways {_f(res.lateral_drift_m)} m")


def _one_line(path: Path, t, res) -> str:
    return (f"{str(path):<40} T={t.T:<3} v={t.velocity:<5g} {res.status:<8} agreement {res.contact_agreement:.3f} "
            f"(chance {res.chance_agreement:.3f}) kappa {_f(res.contact_kappa)} vx err {_f(res.vx_error)} "
            f"heading {_f(res.heading_drift_deg, '.1f')} deg sideways {_f(res.lateral_drift_m, '.2f')} m")


def cmd_train(args: argparse.Namespace) -> int:
    from dataclasses import replace


    require("rsl_rl", "train", "saytap-eval train")  # one line naming the extra, before any simulation

    number(args.envs, "--envs", 1, 65536, integer=True)
    number(args.iterations, "--iterations", 1, 10**7, integer=True)
    if args.max_minutes is not None:
        number(args.max_minutes, "--max-minutes", 0, 10**6, lo_open=True)
    if args.entropy_coef is not None:
        number(args.entropy_coef, "--entropy-coef", 0, 1)
    if args.init_from and not Path(args.init_from).is_file():
        raise UsageError(f"--init-from: no checkpoint at {args.init_from}")
    ppo = PPOConfig(bf16=args.bf16)
    if args.entropy_coef is not None:
        ppo = replace(ppo, entropy_coef=args.entropy_coef)
    sim = replace(default_config(), seed=args.seed, distribution=args.distribution,
                  dynamics_randomization=not args.no_dynamics_randomization, **ablation_options(args))
    train(Path(args.out), args.envs, args.iterations, resume=args.resume, torch_threads=args.torch_threads,
          say=lambda msg: print(msg, flush=True), sim=sim, max_minutes=args.max_minutes,
          checkpoint_every=args.checkpoint_every, ppo=ppo,
          init_from=Path(args.init_from) if args.init_from else None)
    return EXIT_OK


def ablation_options(args: argparse.Namespace) -> dict:
    """``SimConfig`` overrides from ``--look-ahead``, ``--phase-input``, ``--privileged-critic``, ``--foot-clearance``,
    ``--clearance-height``, ``--paper-share`` and ``--reward TERM=WEIGHT``.

    Checked here, before any simulation: a bad value is one line and exit 2.
    """
    from dataclasses import replace


    out: dict = {}
    if args.look_ahead is not None:
        out["look_ahead"] = number(args.look_ahead, "--look-ahead", 1, MAX_LOOK_AHEAD, integer=True)
    if args.phase_input:
        out["phase_input"] = True
    if args.privileged_critic:
        out["privileged_critic"] = True
    weights: dict[str, float] = {}
    for text in args.reward or []:
        key, eq, value = text.partition("=")
        key = key.strip()
        if not eq or key not in RewardScales.__dataclass_fields__ or key == "foot_clearance":
            names = [k for k in RewardScales.__dataclass_fields__ if k != "foot_clearance"]
            raise UsageError(f"--reward {text}: expected TERM=WEIGHT with TERM one of {', '.join(names)} "
                             "(the clearance term has --foot-clearance)")
        if key in weights:
            raise UsageError(f"--reward {key} given twice")
        try:  # the same rule as an ablation variant's `contact=-2` (one parser per setting)
            weights[key] = PARSERS[key](key, value.strip())
        except ValueError as exc:
            raise UsageError(f"--reward {exc}") from None
    if args.foot_clearance is not None:
        weights["foot_clearance"] = number(args.foot_clearance, "--foot-clearance", 0, 10)
    if weights:
        out["rewards"] = replace(RewardScales(), **weights)
    if args.clearance_height is not None:
        out["clearance_height"] = number(args.clearance_height, "--clearance-height", 0, 0.3, lo_open=True)
    if args.paper_share is not None:
        if args.distribution != "wide":
            raise UsageError("--paper-share needs --distribution wide")
        try:  # the ablation variant's rule (`paper_share=0.4`), one parser per setting
            out["paper_share"] = PARSERS["paper_share"]("paper_share", str(args.paper_share))
        except ValueError as exc:
            raise UsageError(f"--paper-share: {exc}") from None
    return out


def cmd_bench(args: argparse.Namespace) -> int:
    if args.dynamics == "list":
        print(dynamics_listing())
        return EXIT_OK
    dynamics = check_dynamics(args.dynamics)

    seeds = DEFAULT_SEEDS[args.suite] if args.seeds is None else args.seeds
    number(seeds, "--seeds", 1, 100, integer=True)
    number(args.seconds, "--seconds", 0, MAX_SIM_SECONDS, lo_open=True)  # nan or 1e8: exit 2, not MemoryError
    policy = resolve_controller(args.controller, args.policy)
    try:
        df = run_benchmark(policy, suite=args.suite, seeds=seeds, seconds=args.seconds, dynamics=dynamics)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    text = benchmark_tables(df)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    if args.csv:
        df.to_csv(args.csv, index=False)
    return EXIT_OK
