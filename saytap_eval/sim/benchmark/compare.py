"""A card's comparison with another controller's card: the shares side by side, and paired by run.

Two cards run the same cases (the suites are seeded: ``suites.py``), so each run of one has its twin
in the other. The shares alone cannot say whether a difference of a few runs is more than chance;
McNemar's exact test on the discordant runs (goals met by only one of the two) can, and it is the
test the docs quote for every controller change. The twin of a run is the other card's run with the
same suite, dynamics, seed, case, T, duty and velocity (and the same position among equal ones);
where the two cards do not hold the same runs for a suite and preset, no pairing is made up.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from saytap_eval.runs.summary import mcnemar_exact
from saytap_eval.sim.benchmark.run import summary_row

KEY = ["suite", "dynamics", "seed", "case", "T", "duty", "velocity"]
"""The columns of ``benchmark.csv`` that name a run; with the run's position among equal keys, its twin's."""


def paired(this: pd.DataFrame, that: pd.DataFrame) -> dict | None:
    """Goals met by only this card's run, by only its twin, and the exact McNemar p of the two counts.

    Args:
        this, that: one suite and preset's rows of two ``benchmark.csv`` files (``goals_met`` and ``KEY``).

    Returns:
        ``{"only_this", "only_that", "both", "neither", "p"}``, or None when the two do not hold
        the same runs (another seed count, horizon or suite version): a pairing would be made up.
    """
    a, b = _keyed(this), _keyed(that)
    if len(a) != len(b) or set(a.index) != set(b.index):
        return None
    x, y = a["goals_met"].astype(bool), b.loc[a.index, "goals_met"].astype(bool)
    only_this, only_that = int((x & ~y).sum()), int((~x & y).sum())
    return {"only_this": only_this, "only_that": only_that, "both": int((x & y).sum()),
            "neither": int((~x & ~y).sum()), "p": mcnemar_exact(only_this, only_that)}


def _keyed(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` indexed by its runs' names (``KEY`` as text, and the position among equal ones): numbers
    as 6 significant digits, so a frame in memory and the same frame read from CSV (where an int
    column with a gap turns float) name their runs alike, and a stand's NaN duty matches."""
    cols = [df[c].astype(str) if c in ("suite", "dynamics", "case") else
            pd.to_numeric(df[c]).map(lambda v: f"{v:.6g}") for c in KEY]
    names = pd.concat(cols, axis=1).agg("|".join, axis=1)
    return df.set_index(names + "#" + names.groupby(names).cumcount().astype(str))


def comparison(frames: dict[tuple[str, str], pd.DataFrame], other: Path) -> str:
    """This controller beside another one: its ``benchmark_summary.csv``'s shares and, where its
    ``benchmark.csv`` holds the same runs, the paired counts with McNemar's p ("" if it has no summary)."""
    other = Path(other)
    path = other / "benchmark_summary.csv"
    if not path.exists():
        return ""
    theirs = {(r["suite"], r["dynamics"]): r for r in pd.read_csv(path).to_dict("records")}
    rows = pd.read_csv(other / "benchmark.csv") if (other / "benchmark.csv").exists() else None
    lines = [f"## Compared with `{other}`", "",
             "Paired: the runs whose goals only this controller meets and only that one meets (the same cases, "
             "`saytap_eval/sim/benchmark/compare.py`), with the exact McNemar p of the two counts; `-` where "
             "the two cards do not hold the same runs.", "",
             "| suite | dynamics | goals met (this / that) | only this / only that | McNemar p | agreement | kappa | "
             "swing recall | falls |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key, df in frames.items():
        if not len(df) or key not in theirs:
            continue
        a, b = summary_row(df), theirs[key]
        pair = None if rows is None else paired(df, rows[(rows["suite"] == key[0]) & (rows["dynamics"] == key[1])])
        counts = "-" if pair is None else f"{pair['only_this']} / {pair['only_that']}"
        p = "-" if pair is None else f"{pair['p']:.3g}"
        lines.append(f"| {key[0]} | {key[1]} | {a['goals_met']:.0%} / {b['goals_met']:.0%} | {counts} | {p} | "
                     f"{a['agreement']:.3f} / {b['agreement']:.3f} | {a['kappa']:.3f} / {b['kappa']:.3f} | "
                     f"{a['swing_recall']:.3f} / {b['swing_recall']:.3f} | {a['falls']}/{a['runs']} / "
                     f"{b['falls']}/{b['runs']} |")
    return "\n".join(lines)
