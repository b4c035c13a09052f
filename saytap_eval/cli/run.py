"""``saytap-eval run`` and ``saytap-eval recordings``: arguments in, :func:`run_experiment` out.

Only parsing and printing live here; the experiment itself is :mod:`saytap_eval.experiment.runner`.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import fields, replace
from pathlib import Path

from saytap_eval.cli.options import EXIT_CODES_HELP, check_run_args, resume_args
from saytap_eval.cli.sim import add_controller_options
from saytap_eval.errors import EXIT_FAIL, EXIT_OK, UsageError
from saytap_eval.experiment.runner import OutputOptions, run_answer_formats, run_experiment
from saytap_eval.harness.providers import get_spec, names
from saytap_eval.harness.recordings import REPLAY_FIX as RERECORD_HINT  # re-exported: the regression test names it
from saytap_eval.harness.recordings import listing, recorded_interfaces
from saytap_eval.language.commands import select
from saytap_eval.language.interfaces import names as interface_names
from saytap_eval.runs.config import RunConfig
from saytap_eval.sim.dynamics import NOMINAL, check_dynamics, dynamics_listing


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run the experiment (replays the shipped recordings when no --model is given)",
                       epilog=EXIT_CODES_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--interface", default="ours", help="ours, gait, sinusoid, a comma list, or all")
    p.add_argument("--model", default="replay",
                   help=f"<provider>/<name> with a provider of {', '.join(names())}; replay = the shipped recordings, "
                        "replay/<set> another set (see `saytap-eval recordings`)")
    p.add_argument("--commands", default="all", help="basic, extended, all, or ids like 1,3,6-8")
    p.add_argument("--trials", type=int, default=5)
    p.add_argument("--temperature", type=float, default=0.5)
    p.add_argument("--max-tokens", type=int, default=256)
    p.add_argument("--concurrency", type=int, default=4)
    # Each provider's own options, named by its options object (flag -> field); None = not given.
    # A numeric option parses as its default's type, so the options object holds a number, not text.
    for name in names():
        for f in fields(get_spec(name).options):
            kind = type(f.default) if isinstance(f.default, (int, float)) and not isinstance(f.default, bool) else str
            p.add_argument(f.metadata["flag"], default=None, type=kind,
                           help=f"[{name}] {f.metadata['help']} (default {f.default})")
    p.add_argument("--out", default=None, help="run folder (default: a new folder under ./results/)")
    p.add_argument("--resume", default=None, metavar="DIR", help="continue an interrupted run in DIR")
    p.add_argument("--record", action="store_true", help="write received answers to ./results/recordings/<model>/")
    p.add_argument("--no-sim", action="store_true", help="skip closed-loop execution in the simulator")
    p.add_argument("--sim-seconds", type=float, default=10.0)
    p.add_argument("--sim-seed", type=int, default=0, metavar="N",
                   help="the closed loop's initial-state seed, for the controller and the reference (default 0)")
    p.add_argument("--dynamics", default=NOMINAL, metavar="NAME",
                   help="closed-loop dynamics preset (default nominal); `list` shows them")
    add_controller_options(p)
    p.add_argument("--no-reference", action="store_true",
                   help="do not also walk the accepted templates with the reference controller (mpc)")
    p.add_argument("--no-envelope", action="store_true",
                   help="walk every template, also those the controller's envelope (envelope.json) declines")
    p.add_argument("--no-report", action="store_true", help="do not write the HTML report")
    p.add_argument("--no-clips", action="store_true",
                   help="do not render the closed loop's clips for the report (about a minute on two cores)")
    p.add_argument("--baseline", default=None, help="compare with a stored summary; exit 1 if scores fell")
    p.add_argument("--write-baseline", default=None, help="store this run's summary as a baseline")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--answer-format", choices=("free", "structured", "both"), default="free",
                   help="free text (the paper's setting); structured: send each interface's JSON schema as "
                        "response_format; both: a free run and a structured run (<out>-structured), one report")
    p.add_argument("--structured", dest="answer_format", action="store_const", const="structured",
                   help="the same as --answer-format structured")
    p.set_defaults(fn=cmd_run)
    p.set_defaults(run_defaults=vars(p.parse_args([])))  # --resume DIR fills the options left at these

    p = sub.add_parser("recordings", help="list the recording sets --model replay/<set> can use")
    p.set_defaults(fn=cmd_recordings)


def config_from_args(args: argparse.Namespace):
    """The run's config, its provider's options and the output options, from parsed arguments."""

    interfaces = interface_names() if args.interface == "all" else [s.strip() for s in args.interface.split(",")]
    formats = {"free": (False,), "structured": (True,), "both": (False, True)}[args.answer_format]
    if args.interface == "all" and args.model.partition("/")[0] == "replay":
        interfaces = _recorded(interfaces, args.model.partition("/")[2] or None, formats)
    try:
        commands = tuple(c.id for c in select(args.commands))
    except (KeyError, ValueError) as exc:
        raise UsageError(exc.args[0]) from None
    cfg = RunConfig(interfaces=tuple(interfaces), commands=commands, model=args.model, trials=args.trials,
                    temperature=args.temperature, max_tokens=args.max_tokens, concurrency=args.concurrency,
                    record=args.record, simulate=not args.no_sim, sim_seconds=args.sim_seconds,
                    sim_seed=args.sim_seed, structured=args.answer_format == "structured")
    if cfg.provider not in names():
        raise UsageError(f"--model {args.model!r}: use <provider>/<name> with a provider of {', '.join(names())}, "
                         "or replay")
    spec = get_spec(cfg.provider)
    given = {}
    for name in names():
        for f in fields(get_spec(name).options):
            value = getattr(args, f.metadata["flag"].lstrip("-").replace("-", "_"))
            if value is None:
                continue
            if name != spec.name:
                raise UsageError(f"{f.metadata['flag']} is an option of the {name} provider, not of {spec.name}")
            given[f.name] = value
    if args.resume and args.out:
        raise UsageError("give either --out or --resume, not both")
    output = OutputOptions(out=Path(args.resume or args.out) if (args.resume or args.out) else None,
                           resume=bool(args.resume), report=not args.no_report, clips=not args.no_clips,
                           baseline=Path(args.baseline) if args.baseline else None,
                           write_baseline=Path(args.write_baseline) if args.write_baseline else None)
    return cfg, spec.options(**given), output


def _recorded(interfaces: list[str], set_name: str | None, formats: tuple[bool, ...] = (False,)) -> list[str]:
    """``--interface all`` in a replay: the registered interfaces the recording set has answers for
    in every asked format (free, ``--structured`` or both; a new interface has none until someone
    records it); the others are named on stderr."""

    found = recorded_interfaces(set_name)
    if found is None:
        return interfaces  # the replay provider reports a missing or broken set itself
    have = set.intersection(*(found[structured] for structured in formats))
    missing = [i for i in interfaces if i not in have]
    if missing:
        kept = ", ".join(i for i in interfaces if i in have) or "all of them (the replay names what is missing)"
        what = {(False,): "", (True,): "structured ", (False, True): "free and structured "}[formats]
        print(f"saytap-eval: note: no recorded {what}answers for interface "
              f"{', '.join(missing)}; replaying {kept} (record with --record --model local/<name> ...)",
              file=sys.stderr)
    return [i for i in interfaces if i in have] or interfaces


def cmd_run(args: argparse.Namespace) -> int:
    if args.resume:  # the run's own options, unless given again (then they must match)
        args = resume_args(args, args.run_defaults)
    check_run_args(args)  # every number and path, before any request or simulation
    if args.dynamics == "list":
        print(dynamics_listing())
        return EXIT_OK
    cfg, options, output = config_from_args(args)
    cfg = replace(cfg, sim_dynamics=check_dynamics(args.dynamics).name)
    if args.policy is not None:
        cfg = replace(cfg, sim_policy=args.policy)
    if args.controller is not None:
        cfg = replace(cfg, sim_controller=args.controller)
    if args.no_reference:
        cfg = replace(cfg, sim_reference=False)
    if args.no_envelope:
        cfg = replace(cfg, sim_envelope=False)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    progress = None if args.quiet else _progress_bar()
    if args.answer_format == "both":
        run_answer_formats(cfg, options=options, output=output, say=say, progress=progress)
        return EXIT_OK
    result = run_experiment(cfg, options=options, output=output, say=say, progress=progress)
    for line in result.fell + result.moved:
        print(("FELL  " if line in result.fell else "MOVED ") + line, file=sys.stderr)
    if result.fell or result.moved:
        print(RERECORD_HINT, file=sys.stderr)
    return EXIT_FAIL if result.fell else EXIT_OK


def cmd_recordings(args: argparse.Namespace) -> int:
    for line in listing():  # a broken set is listed with its error (file:line), not fatal
        print(line)
    return EXIT_OK


def _progress_bar():
    from tqdm import tqdm

    bar: dict = {}

    def update(done: int, total: int) -> None:
        if "b" not in bar:  # a new bar per run (--answer-format both runs twice)
            bar["b"] = tqdm(total=total, desc="sampling", unit="answer", file=sys.stderr, leave=False)
        if done:
            bar["b"].update(1)
        if done == total:
            bar.pop("b").close()

    return update
