"""``saytap-eval report RUN_DIR [RUN_DIR ...] [--out DIR]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import EXIT_OK, UsageError


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="write an HTML report of one or more run folders")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", default=None, help="report folder (default reports/<run names>)")
    p.set_defaults(fn=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    from .report import write_report

    for r in args.runs:
        if not (Path(r) / "summary.json").exists():
            raise UsageError(f"{r} is not a finished run folder (no summary.json)")
    print(write_report([Path(r) for r in args.runs], Path(args.out) if args.out else None))
    return EXIT_OK
