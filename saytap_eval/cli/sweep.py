"""``saytap-eval sweep GRID.toml`` and ``saytap-eval import-inspect LOG --out DIR``: arguments in,
:func:`saytap_eval.sweep.run.run_sweep` and :func:`saytap_eval.integrations.inspect_log.import_log` out."""

from __future__ import annotations

import argparse
from pathlib import Path

from saytap_eval.cli.options import EXIT_CODES_HELP
from saytap_eval.errors import EXIT_OK, ToolError, UsageError, number
from saytap_eval.paths import results_dir
from saytap_eval.sweep.cell import cell_dir
from saytap_eval.sweep.executors import EXECUTORS
from saytap_eval.sweep.grid import load_grid
from saytap_eval.sweep.run import check_sweep_out, plan, run_sweep

MAX_JOBS = 256


def add_subcommand(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="run a grid of runs (models x interfaces x controllers x dynamics x ...)",
                       epilog=EXIT_CODES_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("grid", metavar="GRID.toml", help="the grid file (docs/sweeps.md; bench/sweeps/example.toml)")
    p.add_argument("--out", default=None, help="the sweep folder (default ./results/sweeps/<grid name>); a rerun "
                   "into the same folder skips finished cells and resumes half-finished ones")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local: one process per cell (default); ray: one Ray task per cell (the ray extra)")
    p.add_argument("--jobs", type=int, default=None,
                   help="cells at once (local; default 1), or the CPUs of a local Ray (default all)")
    p.add_argument("--ray-address", default=None, metavar="ADDR",
                   help="a Ray cluster to join (ray://host:10001 or auto); default a local Ray")
    p.add_argument("--retries", type=int, default=0, help="times a lost cell (its worker died) is started again "
                   "within this sweep (default 0: the next sweep resumes it)")
    p.add_argument("--list", action="store_true", help="print the cells and their state; run nothing")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(fn=cmd_sweep)

    p = sub.add_parser("import-inspect", help="turn an inspect_ai log of a SayTap task into a run folder",
                       epilog=EXIT_CODES_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("log", metavar="LOG", help="an inspect eval log (.eval or .json) of a saytap_eval/<interface> task")
    p.add_argument("--out", required=True, help="the run folder to write (a missing or empty folder)")
    p.add_argument("--no-sim", action="store_true", help="skip the closed loop")
    p.add_argument("--sim-seconds", type=float, default=10.0)
    p.add_argument("--dynamics", default="nominal", metavar="NAME", help="closed-loop dynamics preset")
    p.add_argument("--controller", default=None, metavar="NAME", help="closed-loop controller by name")
    p.add_argument("--no-reference", action="store_true",
                   help="do not also walk the accepted templates with the reference controller (mpc)")
    p.add_argument("--no-report", action="store_true", help="do not write the HTML report")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(fn=cmd_import_inspect)


def cmd_sweep(args: argparse.Namespace) -> int:
    if args.jobs is not None:
        number(args.jobs, "--jobs", 1, MAX_JOBS, integer=True)
    number(args.retries, "--retries", 0, 100, integer=True)
    if args.ray_address and args.executor != "ray":
        raise UsageError("--ray-address needs --executor ray")
    grid = load_grid(args.grid)
    out = Path(args.out) if args.out else results_dir() / "sweeps" / Path(args.grid).stem
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    if args.list:
        check_sweep_out(out)
        for cell, state in plan(grid, out.absolute()):
            print(f"{state:<8} {cell.name}  ->  {cell_dir(out, cell.name)}")
        return EXIT_OK
    jobs = args.jobs if args.jobs is not None else (None if args.executor == "ray" else 1)
    result = run_sweep(grid, out, executor=args.executor, jobs=jobs, ray_address=args.ray_address,
                       retries=args.retries, say=say)
    if result.failed:
        names = ", ".join(r["name"] for r in result.failed[:5]) + (" ..." if len(result.failed) > 5 else "")
        raise ToolError(f"{len(result.failed)} of {len(result.cells)} cells did not finish ({names}); their logs are "
                        f"in {result.out / 'logs'}; run the same command again to redo them")
    return EXIT_OK


def cmd_import_inspect(args: argparse.Namespace) -> int:
    from saytap_eval.integrations.inspect_log import ImportOptions, import_log

    number(args.sim_seconds, "--sim-seconds", 0, 600, lo_open=True)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    result = import_log(Path(args.log), Path(args.out), ImportOptions(
        simulate=not args.no_sim, sim_seconds=args.sim_seconds, dynamics=args.dynamics, controller=args.controller,
        reference=not args.no_reference, report=not args.no_report), say=say)
    print(result.out)
    return EXIT_OK
