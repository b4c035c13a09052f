"""``saytap-eval run``: the paper's experiment, live or replayed."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from ..cli import EXIT_FAIL, EXIT_OK, EXIT_TOOL, UsageError
from .config import default_config
from .providers import FatalProviderError, Provider

RERECORD_HINT = ("If the change is intended: re-record with `saytap-eval run --record --model local/<name> --gguf FILE "
                 "--interface all --commands all`, or re-baseline with `saytap-eval run --interface all --no-sim "
                 "--write-baseline tests/baselines/replay_summary.json`.")


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="run the experiment (replays the shipped recordings when no --model is given)")
    p.add_argument("--interface", default="ours", help="ours, gait, sinusoid, a comma list, or all")
    p.add_argument("--model", default=None, help="openai/<name>, local/<name> (with --gguf) or replay[/<set>]")
    p.add_argument("--commands", default="all", help="basic, extended, all, or ids like 1,3,6-8")
    p.add_argument("--trials", type=int, default=5)
    p.add_argument("--temperature", type=float, default=0.5)
    p.add_argument("--max-tokens", type=int, default=256)
    p.add_argument("--concurrency", type=int, default=4)
    p.add_argument("--base-url", default="https://api.openai.com/v1")
    p.add_argument("--api-key-env", default="OPENAI_API_KEY", help="environment variable holding the API key")
    p.add_argument("--gguf", default=None, help="GGUF file for --model local/<name>")
    p.add_argument("--out", default=None, help="run folder (default: a new folder under results/)")
    p.add_argument("--resume", default=None, metavar="DIR", help="continue an interrupted run in DIR")
    p.add_argument("--record", action="store_true", help="write received answers to results/recordings/<model>/")
    p.add_argument("--no-sim", action="store_true", help="skip closed-loop execution in the simulator")
    p.add_argument("--sim-seconds", type=float, default=10.0)
    p.add_argument("--no-report", action="store_true", help="do not write the HTML report")
    p.add_argument("--baseline", default=None, help="compare with a stored summary; exit 1 if scores fell")
    p.add_argument("--write-baseline", default=None, help="store this run's summary as a baseline")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(fn=cmd_run)


def config_from_args(args: argparse.Namespace):
    from ..commands import select
    from ..interfaces import names

    wanted = names() if args.interface == "all" else [s.strip() for s in args.interface.split(",")]
    unknown = [w for w in wanted if w not in names()]
    if unknown:
        raise UsageError(f"unknown interface {', '.join(unknown)}; registered: {', '.join(names())}, or all")
    try:
        cmds = tuple(c.id for c in select(args.commands))
    except (KeyError, ValueError) as exc:
        raise UsageError(exc.args[0]) from None
    if args.trials < 1 or args.concurrency < 1:
        raise UsageError("--trials and --concurrency must be at least 1")
    model = args.model or "replay"
    if not (model == "replay" or model.split("/", 1)[0] in ("replay", "openai", "local") and "/" in model):
        raise UsageError(f"--model {model!r}: use openai/<name>, local/<name> or replay[/<set>]")
    if model.startswith("local/") and not args.gguf:
        raise UsageError("--model local/<name> needs --gguf FILE")
    if args.record and model.startswith("replay"):
        raise UsageError("--record needs a live model (openai/... or local/...)")
    return replace(default_config(), interfaces=tuple(wanted), commands=cmds, model=model, trials=args.trials,
                   temperature=args.temperature, max_tokens=args.max_tokens, concurrency=args.concurrency,
                   base_url=args.base_url, api_key_env=args.api_key_env, gguf=args.gguf, record=args.record,
                   simulate=not args.no_sim, sim_seconds=args.sim_seconds)


def make_provider(cfg) -> Provider:
    kind, _, name = cfg.model.partition("/")
    if kind == "replay":
        from .recordings import ReplayProvider
        return ReplayProvider(name or None)
    if kind == "openai":
        from .openai_provider import OpenAIProvider
        return OpenAIProvider(name, base_url=cfg.base_url, api_key_env=cfg.api_key_env)
    from .local import LocalProvider
    return LocalProvider(cfg.gguf, log_path=Path("llama_server.log"))


def cmd_run(args: argparse.Namespace) -> int:
    from .outputs import baseline_body, compare_baseline, write_outputs
    from .run import ConfigMismatch, default_out, sample_all
    from .summary import format_table

    cfg = config_from_args(args)
    if args.resume and args.out:
        raise UsageError("give either --out or --resume, not both")
    out = Path(args.resume or args.out or default_out())
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    if cfg.model.startswith("replay"):
        say(f"Replaying recorded answers (no model is called): {cfg.model}")
    else:
        say(f"Sampling live from {cfg.model}" + (f" at {cfg.base_url}" if cfg.model.startswith("openai/") else ""))
    try:
        provider = make_provider(cfg)
    except FatalProviderError as exc:
        print(f"saytap-eval: error: {exc}", file=sys.stderr)
        return EXIT_TOOL
    recorder = None
    try:
        with provider:
            if cfg.record:
                from ..paths import recordings_dir
                from .recordings import RecordingWriter
                recorder = RecordingWriter(recordings_dir() / provider.describe().get("model", cfg.model).replace("/", "_"),
                                           dict(provider.describe(), temperature=cfg.temperature, max_tokens=cfg.max_tokens,
                                                seeds="derive_seed(interface, command, trial)"))
            records = sample_all(cfg, out, provider, resume=bool(args.resume), recorder=recorder,
                                 progress=None if args.quiet else _progress_bar())
            provenance = json.loads((out / "config.json").read_text())
    except ConfigMismatch as exc:
        raise UsageError(str(exc)) from None
    except FatalProviderError as exc:
        print(f"\nsaytap-eval: error: {exc}\nAnswers received so far are kept in {out}", file=sys.stderr)
        return EXIT_TOOL
    finally:
        if recorder is not None:
            recorder.close()
    if cfg.simulate:
        from ..closed_loop import add_closed_loop
        records = add_closed_loop(records, out, cfg.sim_seconds, say=say)
    summary = write_outputs(out, records, provenance)
    say(format_table(summary))
    say(f"results: {out}")
    if not args.no_report:
        from ..report import write_report
        say(f"report: {write_report([out])}")
    if args.write_baseline:
        Path(args.write_baseline).write_text(json.dumps(baseline_body(summary), indent=2) + "\n")
        say(f"baseline written: {args.write_baseline}")
    if args.baseline:
        fell, moved = compare_baseline(summary, json.loads(Path(args.baseline).read_text()))
        for line in fell + moved:
            print(("FELL  " if line in fell else "MOVED ") + line, file=sys.stderr)
        if fell or moved:
            print(RERECORD_HINT, file=sys.stderr)
        if fell:
            return EXIT_FAIL
    return EXIT_OK


def _progress_bar():
    from tqdm import tqdm

    bar: dict = {}

    def update(done: int, total: int) -> None:
        if "b" not in bar:
            bar["b"] = tqdm(total=total, desc="sampling", unit="answer", file=sys.stderr, leave=False)
        bar["b"].update(1)
        if done == total:
            bar["b"].close()

    return update
