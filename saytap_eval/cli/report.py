"""``saytap-eval report RUN_DIR [RUN_DIR ...] [--out DIR]``."""

from __future__ import annotations

import argparse
from pathlib import Path

from saytap_eval.errors import EXIT_OK, UsageError
from saytap_eval.report import write_report
from saytap_eval.report.load import load_run
from saytap_eval.report.page import check_report_out
from saytap_eval.runs.prices import load_prices
from saytap_eval.runs.summary import format_paired, report_tables


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="write an HTML report of one or more run folders")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", default=None, help="report folder (default reports/<run names>)")
    p.add_argument("--prices", default=None, metavar="FILE",
                   help="TOML or JSON: per model, USD per million input and output tokens (adds the cost)")
    p.set_defaults(fn=cmd_report)


def cmd_report(args: argparse.Namespace) -> int:
    if args.out:
        check_report_out(Path(args.out))  # before any run is read: a file or a foreign folder is refused
    for r in args.runs:
        if not (Path(r) / "summary.json").exists():
            raise UsageError(f"{r} is not a finished run folder (no summary.json)")

    try:
        prices = load_prices(args.prices) if args.prices else None
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    page = write_report([Path(r) for r in args.runs], Path(args.out) if args.out else None, prices=prices)
    if len(args.runs) == 2:  # the paired comparison on the terminal as well

        runs = [load_run(Path(r)) for r in args.runs]
        print(format_paired(report_tables([(r.label, r.records, r.summary) for r in runs])["paired"]))
    print(page)
    return EXIT_OK
