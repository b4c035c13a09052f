"""Which learned controller is the default: the one name in ``policy/default.toml``."""

from __future__ import annotations

import tomllib
from pathlib import Path

from saytap_eval.errors import UsageError
from saytap_eval.paths import policy_dir

DEFAULT_FILE = "default.toml"


def default_name() -> str:
    """The name ``policy/default.toml`` gives (a folder of ``policy/``)."""
    f = policy_dir() / DEFAULT_FILE
    try:
        name = tomllib.loads(f.read_text())["default"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as exc:
        raise UsageError(f"{f}: cannot read the default controller's name ({type(exc).__name__}: {exc})") from None
    if not isinstance(name, str) or not (policy_dir() / name / "policy.pt").is_file():
        raise UsageError(f"{f}: default = {name!r} is not a folder of policy/ with a policy.pt")
    return name


def default_policy_path() -> Path:
    """The default controller's weights (``policy/<default>/policy.pt``)."""
    return policy_dir() / default_name() / "policy.pt"
