"""Ablation variants of the controller's training (issue 9, item 3) and the table comparing them.

A variant is ``baseline`` or settings joined by ``+``, each one option of ``SimConfig`` that is off
in the paper's configuration::

    look_ahead=8            the contact window covers 8 steps (paper: L_w = 5; obs.py)
    phase_input             the observation gets sin/cos of the cycle position (obs.py)
    privileged_critic       the critic also sees dynamics, foot contacts and heights (privileged.py)
    foot_clearance=0.5      the swing-foot height reward with weight 0.5 (rewards.py)
    clearance_height=0.1    the height that term pays for in full (default 0.08 m)
    paper_share=0.4         the wide distribution draws the paper's generator 40% of the time (wide.py)
    contact=-2              any of App. B's reward weights (``RewardScales``), here w3 doubled

for example ``look_ahead=8+phase_input``. ``bench/ablate.py`` trains each variant from the same
seed and start and evaluates it on the benchmark suites; ``table`` sets them beside the baseline.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

import pandas as pd

from saytap_eval.sim.config import MAX_TERMINATION, RewardScales, SimConfig
from saytap_eval.sim.obs import MAX_LOOK_AHEAD

BASELINE = "baseline"
MAX_CLEARANCE_SCALE = 10.0


def _number(key: str, value: str | None, kind, lo: float, hi: float, lo_open: bool = False):
    if value is None:
        raise ValueError(f"{key} needs a value ({key}=...)")
    try:
        x = kind(value)
    except ValueError:
        raise ValueError(f"{key}={value}: not a {'whole ' if kind is int else ''}number") from None
    if not (lo < x if lo_open else lo <= x) or not x <= hi or x != x:
        raise ValueError(f"{key}={value}: must be in {'(' if lo_open else '['}{lo:g}, {hi:g}]")
    return x


def _flag(key: str, value: str | None) -> bool:
    if value is None or value.lower() in ("1", "true", "yes", "on"):
        return True
    if value.lower() in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"{key}={value}: expected {key} alone, or {key}=true/false")


PARSERS = {
    "look_ahead": lambda k, v: _number(k, v, int, 1, MAX_LOOK_AHEAD),
    "phase_input": _flag,
    "privileged_critic": _flag,
    "foot_clearance": lambda k, v: _number(k, v, float, 0.0, MAX_CLEARANCE_SCALE),
    "clearance_height": lambda k, v: _number(k, v, float, 0.0, 0.3, lo_open=True),
    "paper_share": lambda k, v: _number(k, v, float, 0.0, 0.95, lo_open=True),
}
# The paper's reward weights (App. B) as variants too: a reweighting is the cheapest ablation.
MAX_REWARD_SCALE = 100.0
PARSERS["termination"] = lambda k, v: _number(k, v, float, -MAX_TERMINATION, 0.0)
for _name in RewardScales.__dataclass_fields__:
    PARSERS.setdefault(_name, lambda k, v: _number(k, v, float, -MAX_REWARD_SCALE, MAX_REWARD_SCALE))


@dataclass(frozen=True)
class Variant:
    """One training configuration of an ablation: a name and its overrides of the base ``SimConfig``."""

    name: str
    overrides: tuple[tuple[str, object], ...] = ()

    @property
    def folder(self) -> str:
        """A file-system-safe folder name (the name itself where it already is one)."""
        return re.sub(r"[^A-Za-z0-9_.=+-]", "_", self.name)

    def apply(self, sim: SimConfig) -> SimConfig:
        """``sim`` with this variant's settings (the reward weight inside ``sim.rewards``)."""
        for key, value in self.overrides:
            if key in RewardScales.__dataclass_fields__:
                sim = replace(sim, rewards=replace(sim.rewards, **{key: value}))
            else:
                sim = replace(sim, **{key: value})
        return sim


def parse_variant(text: str) -> Variant:
    """``baseline`` or ``key[=value]+key[=value]...`` -> Variant; ValueError (one line) on a bad one."""
    text = text.strip()
    if text == BASELINE:
        return Variant(BASELINE)
    overrides: dict[str, object] = {}
    for part in text.split("+"):
        key, eq, value = part.strip().partition("=")
        key = key.strip()
        if key not in PARSERS:
            raise ValueError(f"variant {text!r}: unknown setting {key!r}; use {BASELINE} or "
                             f"{', '.join(PARSERS)} joined by '+'")
        if key in overrides:
            raise ValueError(f"variant {text!r}: {key} given twice")
        overrides[key] = PARSERS[key](key, value.strip() if eq else None)
    return Variant(text, tuple(overrides.items()))


def parse_variants(text: str) -> list[Variant]:
    """A comma-separated list of variants, each named once."""
    variants = [parse_variant(t) for t in text.split(",") if t.strip()]
    if not variants:
        raise ValueError("no variants given")
    folders = [v.folder for v in variants]
    dupes = sorted({f for f in folders if folders.count(f) > 1})
    if dupes:
        raise ValueError(f"variant {dupes[0]!r} is listed twice")
    return variants


def table(summaries: dict[str, pd.DataFrame], reference: str,
          iterations: dict[str, int] | None = None) -> tuple[pd.DataFrame, str]:
    """One row per variant and dynamics preset: per suite its goal rate, agreement and falls, and ratios.

    Args:
        summaries: variant name -> its ``benchmark_summary.csv`` (one row per suite and dynamics, bench.summary_row).
        reference: the variant the ratios divide by (the baseline).
        iterations: variant name -> PPO iterations it was trained for (a column, when given).

    Returns:
        the table as a frame, and as markdown (ratios "-" where the reference's value is 0).
    """
    ref = summaries[reference].set_index(["suite", "dynamics"])
    suites = list(dict.fromkeys(s for df in summaries.values() for s in df["suite"]))
    rows = []
    for name, df in summaries.items():
        by = df.set_index(["suite", "dynamics"])
        for dyn in dict.fromkeys(df["dynamics"]):
            row: dict = {"variant": name, "dynamics": dyn}
            if iterations is not None:
                row["iterations"] = iterations.get(name)
            for s in suites:
                if (s, dyn) not in by.index:
                    continue
                r = by.loc[(s, dyn)]
                base = ref.loc[(s, dyn)] if (s, dyn) in ref.index else None
                row.update({f"{s}_goals": float(r["goals_met"]), f"{s}_agreement": float(r["agreement"]),
                            f"{s}_falls": int(r["falls"]), f"{s}_runs": int(r["runs"]),
                            f"{s}_goals_ratio": _ratio(r["goals_met"], None if base is None else base["goals_met"]),
                            f"{s}_agreement_ratio": _ratio(r["agreement"], None if base is None else base["agreement"])})
            rows.append(row)
    frame = pd.DataFrame(rows)
    head = ["variant", "dynamics"] + (["iterations"] if iterations is not None else [])
    for s in suites:
        head += [f"{s} goals met", "x ref", f"{s} agreement", "x ref", f"{s} falls"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [row["variant"] + (" (ref)" if row["variant"] == reference else ""), row["dynamics"]]
        if iterations is not None:
            cells.append(str(row["iterations"]))
        for s in suites:
            if f"{s}_goals" not in row:
                cells += ["-"] * 5
                continue
            cells += [f"{row[f'{s}_goals']:.0%}", _fmt(row[f"{s}_goals_ratio"]), f"{row[f'{s}_agreement']:.3f}",
                      _fmt(row[f"{s}_agreement_ratio"]), f"{row[f'{s}_falls']}/{row[f'{s}_runs']}"]
        lines.append("| " + " | ".join(cells) + " |")
    return frame, "\n".join(lines)


def _ratio(x, base) -> float:
    if base is None or not float(base) or base != base:
        return float("nan")
    return float(x) / float(base)


def _fmt(x: float) -> str:
    return "-" if x != x else f"{x:.2f}"
