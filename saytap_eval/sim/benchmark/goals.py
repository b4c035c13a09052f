"""Issue 9's goals for a controller, checked on its benchmark rollouts (one row per run, ``sim/benchmark/run.py``).

Each goal is measured where the card's tables measure it, and says what it found:

- paper suite, nominal: every gait family row (the card's by-family table; stands included) has
  mean contact agreement >= 0.9, kappa >= 0.8 (undefined on all-down stands, so they are left
  out of that one), mean |vx error| <= 0.1 m/s, and no run falls;
- wide suite, nominal: >= 80% of runs meet the per-run goals (``bench.goals_met``), no family
  below 60%, and mean absolute heading drift <= 10 degrees over the rollout on the straight gaits
  (the symmetric stepping families; a limp or a three-legged walk may turn);
- every dynamics preset (nominal included): >= 70% of the wide suite's runs meet the goals and
  <= 2% fall.

The replayed experiment's goal (no falls on checker-accepted templates) is measured on model
answers, not here (``bench/replay_controllers.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

STRAIGHT_GAITS = ("TROT", "PACE", "BOUND", "PRONK", "WALK", "EXAMPLE")
"""Wide-suite families whose body should keep its heading (symmetric left-right stepping)."""


@dataclass(frozen=True)
class Goal:
    """One goal: where, what, the measured value in words, and whether it is met."""

    where: str
    goal: str
    measured: str
    met: bool


def _worst(by: pd.Series, low: bool) -> tuple[str, float]:
    by = by.dropna()
    name = by.idxmin() if low else by.idxmax()
    return str(name), float(by[name])


def paper_goals(df: pd.DataFrame) -> list[Goal]:
    """The paper suite's goals (nominal dynamics): every family row, bound included."""
    fam = df.groupby("family", sort=False)
    where = "paper suite"
    agree_f, agree = _worst(fam["contact_agreement"].mean(), low=True)
    kappa_f, kappa = _worst(fam["contact_kappa"].mean(), low=True)
    vx_f, vx = _worst(fam["vx_error"].mean(), low=False)
    falls = int(df["fell"].astype(bool).sum())
    return [Goal(where, "every family: agreement >= 0.9", f"lowest {agree:.3f} ({agree_f})", agree >= 0.9),
            Goal(where, "every family: kappa >= 0.8", f"lowest {kappa:.3f} ({kappa_f})", kappa >= 0.8),
            Goal(where, "every family: mean vx error <= 0.1 m/s", f"highest {vx:.3f} m/s ({vx_f})", vx <= 0.1),
            Goal(where, "no falls", f"{falls} of {len(df)} runs", falls == 0)]


def wide_goals(df: pd.DataFrame) -> list[Goal]:
    """The wide suite's goals (nominal dynamics)."""
    where = "wide suite"
    share = float(df["goals_met"].mean())
    fam_f, fam = _worst(df.groupby("family", sort=False)["goals_met"].mean(), low=True)
    straight = df[df["family"].isin(STRAIGHT_GAITS)]
    drift_f, drift = _worst(straight.groupby("family", sort=False)["heading_drift_deg"].apply(
        lambda s: s.abs().mean()), low=False)
    return [Goal(where, ">= 80% of runs meet the goals", f"{share:.0%}", share >= 0.8),
            Goal(where, "no family below 60%", f"lowest {fam:.0%} ({fam_f})", fam >= 0.6),
            Goal(where, "straight gaits: mean abs heading drift <= 10 deg", f"highest {drift:.1f} deg ({drift_f})",
                 drift <= 10.0)]


def preset_goals(df: pd.DataFrame, preset: str) -> list[Goal]:
    """A dynamics preset's goals on the wide suite."""
    where = f"wide suite, `{preset}`"
    share, falls = float(df["goals_met"].mean()), float(df["fell"].astype(bool).mean())
    return [Goal(where, ">= 70% of runs meet the goals", f"{share:.0%}", share >= 0.7),
            Goal(where, "falls <= 2%", f"{falls:.1%} ({int(df['fell'].astype(bool).sum())} of {len(df)})",
                 falls <= 0.02)]


def all_goals(frames: dict[tuple[str, str], pd.DataFrame]) -> list[Goal]:
    """Every goal the given benchmark frames (keyed by suite and dynamics) can measure."""
    out: list[Goal] = []
    if len(frames.get(("paper", "nominal"), ())):
        out += paper_goals(frames[("paper", "nominal")])
    if len(frames.get(("wide", "nominal"), ())):
        out += wide_goals(frames[("wide", "nominal")])
    for (suite, dyn), df in frames.items():
        if suite == "wide" and len(df):
            out += preset_goals(df, dyn)
    return out


def markdown(goals: list[Goal]) -> str:
    """The goals as a table, met or not."""
    lines = ["| where | goal | measured | met |", "|---|---|---|---|"]
    lines += [f"| {g.where} | {g.goal} | {g.measured} | {'yes' if g.met else 'no'} |" for g in goals]
    met = sum(g.met for g in goals)
    return "\n".join(lines + ["", f"{met} of {len(goals)} goals met."])
