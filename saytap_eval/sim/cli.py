"""``saytap-eval simulate``, ``train`` and ``bench-controller``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..cli import EXIT_FAIL, EXIT_OK, UsageError


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    from ..interfaces import names

    p = sub.add_parser("simulate", help="run one answer or template closed-loop with the shipped controller")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--response-file", help="a raw model answer (format of --interface)")
    src.add_argument("--template", help="a template file: 4 rows of 0/1 (FL, FR, RL, RR), labelled or not")
    p.add_argument("--interface", choices=names(), default="ours")
    p.add_argument("--velocity", type=float, default=None, help="overrides the answer's velocity")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--policy", default=None, help="controller weights (default: policy/policy.pt)")
    p.add_argument("--model-source", choices=("builtin", "menagerie"), default="builtin",
                   help="menagerie: $MENAGERIE_ROOT/unitree_a1, for sim-to-sim checks")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", default=None, metavar="PNG")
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
    p.set_defaults(fn=cmd_train)

    p = sub.add_parser("bench-controller", help="contact agreement, velocity error and falls per gait")
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--policy", default=None)
    p.add_argument("--out", default=None, help="write the table as markdown here")
    p.set_defaults(fn=cmd_bench)


def read_template(path: Path, velocity: float | None):
    from ..interfaces.ours import parse
    from ..template import Template, TemplateError

    text = path.read_text()
    parsed = parse(text)
    try:
        if parsed.ok:
            return Template.from_rows(parsed.fields["rows"], velocity if velocity is not None else parsed.velocity)
        rows = [ln.strip().split(":")[-1].strip().replace(" ", "") for ln in text.splitlines() if ln.strip()]
        return Template.from_rows(rows, velocity or 0.0)
    except TemplateError as exc:
        raise UsageError(f"{path}: not a template ({exc}); expected 4 rows of 0/1 for FL, FR, RL, RR") from None


def cmd_simulate(args: argparse.Namespace) -> int:
    from ..evaluate import evaluate
    from ..template import Template

    path = Path(args.response_file or args.template)
    if not path.is_file():
        raise UsageError(f"file not found: {path}")
    if args.seconds <= 0:
        raise UsageError("--seconds must be positive")
    if args.template:
        template = read_template(path, args.velocity)
    else:
        from ..commands import get_command
        ev = evaluate(args.interface, get_command(1), path.read_text(errors="replace"), seed=args.seed)
        if ev.template is None:
            raise UsageError(f"{path}: the answer could not be read ({ev.reason})")
        template = ev.template if args.velocity is None else Template(ev.template.pattern, args.velocity)
    from .evaluate import plot, simulate
    from .policy import MLPPolicy

    try:
        policy = MLPPolicy(args.policy)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    try:
        res = simulate([template], policy, seconds=args.seconds, seed=args.seed, model_source=args.model_source)[0]
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    if args.plot:
        plot(res, args.plot, title=f"template T={template.T}, command {template.velocity:g} m/s")
    if args.json:
        print(json.dumps(dict(res.as_dict(), template=template.rows(), velocity=template.velocity)))
    else:
        print(f"template   T={template.T}, velocity {template.velocity:g} m/s, {args.seconds:g} s")
        print(f"status     {res.status}{' (fell)' if res.fell else ''}")
        print(f"contact    {res.contact_agreement:.3f} overall; " +
              ", ".join(f"{k} {v:.3f}" for k, v in res.contact_agreement_per_foot.items()))
        if res.mean_vx is not None:
            print(f"velocity   mean vx {res.mean_vx:.3f} m/s after 1 s, error {res.vx_error:.3f}")
        if args.plot:
            print(f"plot       {args.plot}")
    return EXIT_OK if res.status == "ok" else EXIT_FAIL


def cmd_train(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from .config import default_config
    from .train import train

    if args.envs < 1 or args.iterations < 1:
        raise UsageError("--envs and --iterations must be at least 1")
    train(Path(args.out), args.envs, args.iterations, resume=args.resume, torch_threads=args.torch_threads,
          say=lambda msg: print(msg, flush=True),
          sim=replace(default_config(), seed=args.seed), max_minutes=args.max_minutes,
          checkpoint_every=args.checkpoint_every)
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import benchmark_table, run_benchmark
    from .policy import MLPPolicy

    try:
        policy = MLPPolicy(args.policy)
    except FileNotFoundError as exc:
        raise UsageError(str(exc)) from None
    df = run_benchmark(policy, seeds=args.seeds, seconds=args.seconds)
    table = benchmark_table(df)
    print(table)
    if args.out:
        Path(args.out).write_text(table + "\n")
    return EXIT_OK
