"""Sub-commands that need the harness, the simulator or the trainer (imported lazily)."""

from __future__ import annotations

import argparse


def add_subcommands(sub: argparse._SubParsersAction) -> None:
    """Register run/simulate/train/report; each module adds its own options."""
    for modname in ("harness.cli", "sim.cli", "report_cli"):
        try:
            mod = __import__(f"saytap_eval.{modname}", fromlist=["add_subcommand"])
        except ModuleNotFoundError as exc:
            if not exc.name or not exc.name.startswith("saytap_eval"):
                raise
            continue
        mod.add_subcommand(sub)
