"""The evaluation commands, loaded from ``commands/*.toml`` (paper Tables 1 and 2)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from saytap_eval.paths import commands_dir


@dataclass(frozen=True)
class Command:
    """One command of the benchmark.

    Attributes:
        id: 1-25 basic (Table 1), 26-30 extended (Table 2).
        text: the words sent to the model after ``Input:``.
        expected: what a correct answer does, for people.
        checker: name of the registered checker.
        params: the checker's arguments.
        kind: ``basic`` or ``extended``.
    """

    id: int
    text: str
    expected: str
    checker: str
    params: dict[str, Any] = field(default_factory=dict)
    kind: str = "basic"


@lru_cache(maxsize=1)
def all_commands() -> tuple[Command, ...]:
    """Every command, sorted by id."""
    out = []
    for kind in ("basic", "extended"):
        with open(commands_dir() / f"{kind}.toml", "rb") as fh:
            for raw in tomllib.load(fh)["command"]:
                out.append(Command(kind=kind, **raw))
    out.sort(key=lambda c: c.id)
    ids = [c.id for c in out]
    assert ids == list(range(1, len(ids) + 1)), f"command ids must be 1..N without gaps: {ids}"
    return tuple(out)


def get_command(cid: int) -> Command:
    for c in all_commands():
        if c.id == cid:
            return c
    raise KeyError(f"unknown command id {cid}; valid ids are 1-{len(all_commands())}")


def select(spec: str) -> list[Command]:
    """Commands by ``basic``, ``extended``, ``all`` or a comma list of ids and ranges (``1,3,6-8``)."""
    spec = spec.strip().lower()
    cmds = all_commands()
    if spec in ("basic", "extended"):
        return [c for c in cmds if c.kind == spec]
    if spec == "all":
        return list(cmds)
    chosen: list[Command] = []
    for part in spec.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                chosen.extend(get_command(i) for i in range(lo, hi + 1))
            else:
                chosen.append(get_command(int(part)))
        except ValueError:
            raise ValueError(f"bad command selection {part!r}: use basic, extended, all, or ids like 1,3,6-8") from None
    return chosen
