"""Arguments the bench scripts share: ``NAME=POLICY_PT`` controller pairs."""

from __future__ import annotations

import re
from pathlib import Path

NAME = re.compile(r"[A-Za-z0-9_.+-]+")


def named_policies(texts: list[str], error) -> dict[str, str]:
    """``--policy NAME=POLICY_PT`` values as {name: path}, in order; ``error`` (``ArgumentParser.error``)
    reports a malformed pair, a missing file or a repeated name and exits."""
    pairs: dict[str, str] = {}
    for text in texts:
        name, eq, path = text.partition("=")
        if not eq or not NAME.fullmatch(name) or not Path(path).is_file():
            error(f"--policy {text}: expected NAME=POLICY_PT (NAME of letters, digits, _ . + -) with an existing file")
        if name in pairs:
            error(f"--policy {name} given twice")
        pairs[name] = path
    return pairs
