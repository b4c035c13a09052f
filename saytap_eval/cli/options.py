"""Check every option of ``saytap-eval run`` before any work, and rebuild a resumed run's options.

Every check raises :class:`~saytap_eval.errors.UsageError` with one line naming the option, so a
typo costs nothing: no request is sent, no folder is created, no simulation starts.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, Callable

from saytap_eval.errors import UsageError, check_url, number, printable
from saytap_eval.harness.providers import MAX_TIMEOUT_S, NO_KEY, OpenAIOptions
from saytap_eval.harness.recordings import check_set_name
from saytap_eval.runs.folder import check_out_folder, read_config
from saytap_eval.runs.outputs import read_baseline

# Caps: beyond them an option is a typo, not an experiment (a 1e8 s rollout would exhaust memory).
MAX_SIM_SECONDS = 600.0
MAX_TRIALS = 1000
MAX_CONCURRENCY = 64
MAX_TOKENS = 32768
MAX_SEED = 2**31 - 1  # as the sweep's seeds axis (sweep/grid.py)

EXIT_CODES_HELP = """exit status:
  0    done (for check: the answer is correct)
  1    scores fell below --baseline (for check: the answer is not correct)
  2    bad input: an option, a file or a run folder that cannot be used
  3    the tool failed: a provider refused, every trial failed, a recording is missing,
       the disk is full or a write was refused
  4    an unexpected error (a bug): one line names it and where its traceback was written
  130  interrupted (Ctrl-C); finished trials are kept, continue with --resume DIR
  143  terminated (SIGTERM); as 130"""


def check_commands_spec(spec: str) -> None:
    """Ids outside the command set, reversed ranges (``5-1``) and ids given twice (``1,1``, ``1-3,2``)
    are refused; each range is bounded before a set of its ids is built (``1-100000000`` is a typo)."""
    from saytap_eval.language.commands import all_commands

    s = str(spec).strip().lower()
    if s in ("basic", "extended", "all"):
        return
    top = max(c.id for c in all_commands())
    seen: set[int] = set()
    for part in s.split(","):
        part = part.strip()
        lo_s, _, hi_s = part.partition("-")
        if not (lo_s.strip().isdigit() and (not hi_s or hi_s.strip().isdigit())):
            if part.startswith("-") or "--" in part:
                raise UsageError(f"--commands {spec}: {part!r} is not an id or a range (commands are numbered 1 to {top})")
            continue  # commands.select names the malformed part
        if len(lo_s.strip()) > 6 or len(hi_s.strip()) > 6:
            raise UsageError(f"--commands {spec}: {part}: commands are numbered 1 to {top}")
        lo, hi = int(lo_s), int(hi_s or lo_s)
        if hi_s and hi < lo:
            raise UsageError(f"--commands {spec}: the range {part} goes down; write {hi}-{lo}")
        if lo < 1 or hi > top:
            raise UsageError(f"--commands {spec}: {part}: commands are numbered 1 to {top}")
        ids = range(lo, hi + 1)
        twice = seen.intersection(ids)
        if twice:
            raise UsageError(f"--commands {spec}: command {min(twice)} is given twice")
        seen.update(ids)


def check_baseline_paths(baseline: str | None, write_baseline: str | None) -> None:
    if baseline:
        p = Path(baseline)
        if not p.is_file():
            raise UsageError(f"--baseline {p}: no such file")
        read_baseline(p)  # encoding, JSON, nesting, size and shape, file and line named
    check_output_file(write_baseline, "--write-baseline")


PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def check_output_file(path: str | None, flag: str, suffixes: tuple[str, ...] = ()) -> None:
    """A file the command will write: not a folder, in an existing writable folder, a known suffix."""
    if not path:
        return
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"{flag} {p}: is a folder; give a file name")
    if suffixes and p.suffix.lower() not in suffixes:
        raise UsageError(f"{flag} {p}: use one of {', '.join(suffixes)}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise UsageError(f"{flag} {p}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UsageError(f"{flag} {p}: not writable")


def check_run_args(args: argparse.Namespace) -> None:
    """Every numeric option and path of ``run``, before sampling (raises UsageError)."""

    number(args.temperature, "--temperature", 0, 2)
    number(args.max_tokens, "--max-tokens", 1, MAX_TOKENS, integer=True)
    number(args.trials, "--trials", 1, MAX_TRIALS, integer=True)
    number(args.concurrency, "--concurrency", 1, MAX_CONCURRENCY, integer=True)
    number(args.sim_seconds, "--sim-seconds", 0, MAX_SIM_SECONDS, lo_open=True)
    number(args.sim_seed, "--sim-seed", 0, MAX_SEED, integer=True)
    if getattr(args, "timeout", None) is not None:
        number(args.timeout, "--timeout", 0, MAX_TIMEOUT_S, lo_open=True)
    if getattr(args, "base_url", None) is not None:
        check_url(args.base_url)
    check_commands_spec(args.commands)
    if getattr(args, "record", False) and "/" in str(args.model):
        check_set_name(str(args.model).partition("/")[2].replace("/", "_"))  # the set's folder name, before sampling
    check_baseline_paths(args.baseline, args.write_baseline)
    if args.resume and args.out:
        raise UsageError("give either --out or --resume, not both")
    if args.resume or args.out:
        check_out_folder(Path(args.resume or args.out), resume=bool(args.resume))


# --- --resume DIR: the run's own options -----------------------------------------------------------

def _from_identity(identity: dict) -> dict[str, Any]:
    """Command-line values (dest -> value) that reproduce a stored identity."""
    out: dict[str, Any] = {}
    if "interfaces" in identity:
        out["interface"] = ",".join(identity["interfaces"])
    if "commands" in identity:
        out["commands"] = ",".join(str(c) for c in identity["commands"])
    for k in ("model", "trials", "temperature", "max_tokens", "sim_seconds"):
        if k in identity:
            out[k] = identity[k]
    if "simulate" in identity:
        out["no_sim"] = not identity["simulate"]
    if "structured" in identity:
        out["answer_format"] = "structured" if identity["structured"] else "free"
    if "sim_dynamics" in identity:
        out["dynamics"] = identity["sim_dynamics"]
    if identity.get("sim_policy"):
        out["policy"] = identity["sim_policy"]
    if identity.get("sim_controller"):
        out["controller"] = identity["sim_controller"]
    if "sim_reference" in identity:
        out["no_reference"] = not identity["sim_reference"]
    if "sim_envelope" in identity:
        out["no_envelope"] = not identity["sim_envelope"]
    if "sim_seed" in identity:
        out["sim_seed"] = identity["sim_seed"]
    return out


def resume_args(args: argparse.Namespace, defaults: dict[str, Any],
                say: Callable[[str], None] | None = None) -> argparse.Namespace:
    """``args`` with every option the user left at its default taken from the run being resumed.

    An option given on the command line is kept, so a different value is then refused by the
    identity check with a message naming it. ``defaults`` are the parser's defaults.

    The key variable is the exception: a run folder may come from someone else, and its config.json
    could name any variable and any ``base_url``. So no key variable is read unless ``--api-key-env``
    is given again on this command line (not even ``$OPENAI_API_KEY`` for api.openai.com), and
    ``say`` is told which host the key goes to, or that none is sent.
    """
    say = say or (lambda m: print(f"saytap-eval: note: {printable(m)}", file=sys.stderr, flush=True))
    folder = Path(args.resume)
    check_out_folder(folder, resume=True)
    stored = read_config(folder)
    values = _from_identity(stored["identity"])
    options = stored.get("provider_options") or {}
    if not isinstance(options, dict):
        raise UsageError(f"{folder / 'config.json'}: 'provider_options' is not a table; not a config.json "
                         "written by saytap-eval")
    for dest, value in options.items():
        if value is not None and dest != "api_key_env":  # the key variable: only from this command line
            values[dest] = str(value)
    new = argparse.Namespace(**vars(args))
    for dest, value in values.items():
        if hasattr(new, dest) and getattr(new, dest) == defaults.get(dest):
            setattr(new, dest, value)
    if hasattr(new, "api_key_env") and str(new.model).partition("/")[0] == "openai":
        host = _host(new.base_url or OpenAIOptions.base_url)
        if new.api_key_env is None:
            new.api_key_env = NO_KEY
            named = options.get("api_key_env")
            say(f"resuming sends no API key to {host}"
                + (f" (the run was sampled with --api-key-env {named}; give it again to send that key)" if named else
                   "; give --api-key-env VAR to send the key in $VAR"))
        elif new.api_key_env != NO_KEY:
            say(f"resuming sends the key in ${new.api_key_env} to {host}")
    return new


def _host(url: str) -> str:
    import httpx

    try:
        return httpx.URL(str(url)).host or str(url)
    except Exception:  # check_run_args names a bad URL next
        return str(url)
