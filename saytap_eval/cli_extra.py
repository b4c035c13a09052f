"""Sub-commands that need the harness, the simulator or the trainer (imported lazily)."""

from __future__ import annotations

import argparse


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Register run/simulate/train/report; each module adds its own options."""
    from . import report_cli
    from .harness import cli as harness_cli
    from .sim import cli as sim_cli

    for mod in (harness_cli, sim_cli, report_cli):
        mod.add_subcommand(sub)
