"""The ``saytap-eval`` command line: it parses arguments and maps errors to exit codes.

Exit status: 0 success (or a correct verdict), 1 an incorrect/unparseable answer or scores below
the baseline, 2 a usage or input error, 3 the tool itself failed (a provider error, a missing
recording or optional dependency). The codes and errors live in :mod:`saytap_eval.errors`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from saytap_eval import __version__
from saytap_eval.cli import report as report_cli
from saytap_eval.cli import run as harness_cli
from saytap_eval.cli import sim as sim_cli
from saytap_eval.cli.options import EXIT_CODES_HELP
from saytap_eval.errors import EXIT_FAIL, EXIT_OK, EXIT_TOOL, EXIT_USAGE, ToolError, UsageError
from saytap_eval.harness.providers import REGISTRY as PROVIDERS
from saytap_eval.language.checkers.base import REGISTRY as CHECKERS
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.interfaces import names
from saytap_eval.language.interfaces.base import REGISTRY as INTERFACES
from saytap_eval.language.judge import derive_seed, evaluate
from saytap_eval.language.prompts import render
from saytap_eval.registry import PluginError


def _cmd_check(args: argparse.Namespace) -> int:

    try:
        command = get_command(args.command)
    except KeyError as exc:
        raise UsageError(exc.args[0]) from None
    path = Path(args.response_file)
    if not path.is_file():
        raise UsageError(f"response file not found: {path}")
    text = path.read_text(encoding="utf-8", errors="replace")
    ev = evaluate(args.interface, command, text, seed=derive_seed(args.interface, command.id, args.trial))
    out = {
        "command": command.id,
        "interface": args.interface,
        "velocity": ev.template.velocity if ev.template is not None else None,
        "template": ev.template.rows() if ev.template is not None else None,
        "verdict": ev.verdict,
        "reason": ev.reason,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"command   {command.id}: {command.text}")
        print(f"interface {args.interface}")
        if ev.template is not None:
            print(f"velocity  {ev.template.velocity:g}")
            for foot, row in zip(("FL", "FR", "RL", "RR"), ev.template.rows()):
                print(f"  {foot}: {row}")
        print(f"verdict   {ev.verdict}")
        print(f"reason    {ev.reason}")
    return EXIT_OK if ev.verdict == "correct" else EXIT_FAIL


def _cmd_prompt(args: argparse.Namespace) -> int:

    try:
        command = get_command(args.command)
    except KeyError as exc:
        raise UsageError(exc.args[0]) from None
    sys.stdout.write(render(args.interface, command.text))
    return EXIT_OK


def _cmd_commands(args: argparse.Namespace) -> int:

    for c in all_commands():
        params = ", ".join(f"{k}={v}" for k, v in c.params.items())
        print(f"{c.id:>3}  {c.kind:<8}  {c.text:<72}  {c.checker}({params})")
    return EXIT_OK


def _cmd_interfaces(args: argparse.Namespace) -> int:

    for n in INTERFACES.names():
        iface = INTERFACES.get(n)
        src = INTERFACES.origin(n)
        print(f"{n:<10} {iface.title:<42} {'plugin ' + src if src else 'built-in'}"
              f"{'' if iface.schema else '  (no JSON schema: --structured sends none)'}")
    for reg in (CHECKERS, PROVIDERS):
        for name, p in reg.plugins().items():
            print(f"{reg.kind} {name:<10} plugin {p.origin} ({p.value})")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:

    # plain text for the terminal: the docstring's reST markup would show as ``...``
    p = argparse.ArgumentParser(prog="saytap-eval", description="Evaluate language-to-gait interfaces the way "
                                "SayTap does.", epilog=EXIT_CODES_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"saytap-eval {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True)

    c = sub.add_parser("check", help="judge one raw model answer")
    c.add_argument("--command", type=int, required=True, help="command id (1-30)")
    c.add_argument("--interface", choices=names(), default="ours")
    c.add_argument("--trial", type=int, default=0, help="trial index (seeds Baseline 1's generator)")
    c.add_argument("--json", action="store_true")
    c.add_argument("response_file")
    c.set_defaults(fn=_cmd_check)

    c = sub.add_parser("prompt", help="print the rendered prompt")
    c.add_argument("--interface", choices=names(), default="ours")
    c.add_argument("--command", type=int, required=True)
    c.set_defaults(fn=_cmd_prompt)

    sub.add_parser("commands", help="list the commands and their checkers").set_defaults(fn=_cmd_commands)
    sub.add_parser("interfaces", help="list the registered interfaces").set_defaults(fn=_cmd_interfaces)

    # The heavier sub-commands register their own options; their modules import nothing back from here.

    for mod in (harness_cli, sim_cli, report_cli):
        mod.add_subcommand(sub)
    return p


def main(argv: list[str] | None = None) -> int:

    try:
        parser = build_parser()
    except PluginError as exc:  # a broken installed plugin: name it, no traceback
        print(f"saytap-eval: error: {exc}", file=sys.stderr)
        return EXIT_TOOL
    args = parser.parse_args(argv)
    try:
        return int(args.fn(args))
    except UsageError as exc:
        print(f"saytap-eval: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ToolError, PluginError) as exc:
        # on a terminal a progress bar may hold the line: start a fresh one
        print(f"{chr(10) if sys.stderr.isatty() else ''}saytap-eval: error: {exc}", file=sys.stderr)
        return EXIT_TOOL
    except KeyboardInterrupt:
        print("saytap-eval: interrupted; results written so far are kept", file=sys.stderr)
        return 130

