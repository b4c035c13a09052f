"""The ``saytap-eval`` command line: it parses arguments and maps errors to exit codes.

Exit status: 0 success (or a correct verdict), 1 an incorrect/unparseable answer or scores below
the baseline, 2 a usage or input error, 3 the tool itself failed (a provider error, a missing
recording or optional dependency, a full disk or a permission refused), 4 an unexpected error
(one line naming it and the file its traceback was written to; never 1, which a pipeline reads
as "scores fell"), 130 Ctrl-C and 143 SIGTERM (both print where the answers are kept). The codes
and errors live in :mod:`saytap_eval.errors`; every message is printed through
:func:`~saytap_eval.errors.printable`, since it may quote a server or a file.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import tempfile
import time
import traceback
from pathlib import Path

from saytap_eval import __version__
from saytap_eval.cli import distill as distill_cli
from saytap_eval.cli import report as report_cli
from saytap_eval.cli import run as harness_cli
from saytap_eval.cli import sim as sim_cli
from saytap_eval.cli import sweep as sweep_cli
from saytap_eval.cli.options import EXIT_CODES_HELP
from saytap_eval.errors import (
    EXIT_BUG,
    EXIT_FAIL,
    EXIT_OK,
    EXIT_SIGINT,
    EXIT_SIGTERM,
    EXIT_TOOL,
    EXIT_USAGE,
    ToolError,
    UsageError,
    is_storage_error,
    printable,
    resume_hint,
)
from saytap_eval.harness.providers import REGISTRY as PROVIDERS
from saytap_eval.harness.redact import redact, secrets_from_env
from saytap_eval.language.checkers.base import REGISTRY as CHECKERS
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.interfaces import names
from saytap_eval.language.interfaces.base import REGISTRY as INTERFACES
from saytap_eval.language.judge import derive_seed, evaluate
from saytap_eval.language.prompts import render
from saytap_eval.registry import PluginError

MAX_ANSWER_FILE = 16 * 1024 * 1024  # bytes: far past any answer; a bigger file is a wrong path


def _cmd_check(args: argparse.Namespace) -> int:
    try:
        command = get_command(args.command)
    except KeyError as exc:
        raise UsageError(exc.args[0]) from None
    path = Path(args.response_file)
    if not path.is_file():
        raise UsageError(f"response file not found: {path}")
    if path.stat().st_size > MAX_ANSWER_FILE:
        raise UsageError(f"{path}: {path.stat().st_size} bytes is not one model answer (at most {MAX_ANSWER_FILE})")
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
        print(f"reason    {printable(ev.reason)}")  # it may quote the answer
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

    for mod in (harness_cli, sim_cli, distill_cli, report_cli, sweep_cli):
        mod.add_subcommand(sub)
    return p


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread: everything that handles Ctrl-C (keep the answers, print the
    resume hint) handles it alike; only the exit status differs (143)."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated()


def _out_of(args: argparse.Namespace) -> str | None:
    return getattr(args, "resume", None) or getattr(args, "out", None)


def write_traceback(exc: BaseException, secrets: list[str] = ()) -> Path | None:
    """The traceback of an unexpected error in a file under the system's temporary folder (not the
    run folder, whose files are the run's); None when it cannot be written."""
    # an error message may quote a server: the key is masked here as everywhere else
    text = redact("".join(traceback.format_exception(exc)), secrets)
    name = f"saytap-eval-error-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.txt"
    path = Path(tempfile.gettempdir()) / name
    try:
        path.write_text(text, encoding="utf-8", errors="backslashreplace")
    except OSError:
        return None
    return path


def _error(msg: str, fresh_line: bool = False) -> None:
    # on a terminal a progress bar may hold the line: start a fresh one
    print(f"{chr(10) if fresh_line and sys.stderr.isatty() else ''}saytap-eval: error: {printable(msg)}",
          file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    try:
        parser = build_parser()
    except PluginError as exc:  # a broken installed plugin: name it, no traceback
        _error(str(exc))
        return EXIT_TOOL
    args = parser.parse_args(argv)
    # SIGTERM (a CI job cancelled, `kill`) stops the run as Ctrl-C does; only the main thread may set it
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if _main_thread() else None
    try:
        return _run(args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.fn(args))
    except UsageError as exc:
        _error(str(exc))
        return EXIT_USAGE
    except (ToolError, PluginError) as exc:
        _error(str(exc), fresh_line=True)
        return EXIT_TOOL
    except Terminated:
        print("saytap-eval: terminated (SIGTERM); results written so far are kept", file=sys.stderr)
        return EXIT_SIGTERM
    except KeyboardInterrupt:
        print("saytap-eval: interrupted; results written so far are kept", file=sys.stderr)
        return EXIT_SIGINT
    except OSError as exc:
        if is_storage_error(exc):  # a full disk or a refused permission: the user's to fix, not a bug
            out = _out_of(args)
            _error(f"cannot write {exc.filename or 'a file'}: {exc.strerror}"
                   + (f"; {resume_hint(out)}" if args.fn.__name__ == "cmd_run" else ""), fresh_line=True)
            return EXIT_TOOL
        return _bug(exc, args)
    except (Exception, RecursionError, MemoryError) as exc:
        return _bug(exc, args)


def _bug(exc: BaseException, args: argparse.Namespace) -> int:
    secrets = secrets_from_env(getattr(args, "api_key_env", None), "OPENAI_API_KEY")
    path = write_traceback(exc, secrets)
    where = f"the traceback is in {path}" if path else "the traceback could not be written"
    _error(f"internal error: {type(exc).__name__}: {redact(str(exc)[:300], secrets)} ({where}; please report it)",
           fresh_line=True)
    return EXIT_BUG
