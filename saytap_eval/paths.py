"""Where the toolkit's data folders live (prompts/, commands/, policy/, results/)."""

from __future__ import annotations

import os
from pathlib import Path


def root() -> Path:
    """The project root: ``SAYTAP_EVAL_ROOT`` if set, else the checkout holding this package."""
    env = os.environ.get("SAYTAP_EVAL_ROOT")
    return Path(env) if env else Path(__file__).resolve().parent.parent


def prompts_dir() -> Path:
    return root() / "prompts"


def commands_dir() -> Path:
    return root() / "commands"


def policy_dir() -> Path:
    return root() / "policy"


def results_dir() -> Path:
    return root() / "results"


def recordings_dir() -> Path:
    return results_dir() / "recordings"


def reports_dir() -> Path:
    return root() / "reports"
