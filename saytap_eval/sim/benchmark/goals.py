"""A controller's goals (issue 9's for the learned ones, issue 19's for the reference), checked on its
benchmark rollouts (one row per run, ``sim/benchmark/run.py``).

Each goal is measured where the card's tables measure it, and says what it found:

- paper suite, nominal: every gait family row (the card's by-family table; stands included) has
  mean contact agreement >= 0.9, kappa >= 0.8 (undefined on all-down stands, so they are left
  out of that one), mean |vx error| <= 0.1 m/s, and no run falls;
- wide suite, nominal: >= 80% of runs meet the per-run goals (``bench.goals_met``), no family
  below 60%, and mean absolute heading drift <= 10 degrees over the rollout on the straight gaits
  (the symmetric stepping families; a limp or a three-legged walk may turn);
- every dynamics preset (nominal included): >= 70% of the wide suite's runs meet the goals and
  <= 2% fall;
- a distilled student (issue 20) also: its wide-suite share within 5 points of its teacher's.

The replayed experiment's goal (no falls on checker-accepted templates) is measured on model
answers, not here (``bench/replay_controllers.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

STRAIGHT_GAITS = ("TROT", "PACE", "BOUND", "PRONK", "WALK", "EXAMPLE")
"""Wide-suite families whose body should keep its heading (symmetric left-right stepping)."""


@dataclass(frozen=True)
class GoalSet:
    """The thresholds an issue set for a controller (shares of runs, falls, per-run kappa).

    Attributes:
        name: whose goals (shown in the card's heading).
        wide_share: share of wide-suite runs (nominal) that must meet the per-run goals.
        family_min: the lowest share any wide-suite family may have.
        preset_share: share of wide-suite runs under each preset that must meet the goals.
        preset_falls: the largest share of falls under each preset.
        run_kappa: an extra per-run goal, kappa >= this (None: not a per-run goal; undefined kappa,
            on a constant pattern, passes).
        teacher_gap: a distilled student's wide-suite share (nominal) may trail its teacher's by at
            most this (the teacher's from ``policy/mpc/benchmark.csv``); None: no such goal.
    """

    name: str
    wide_share: float = 0.8
    family_min: float = 0.6
    preset_share: float = 0.7
    preset_falls: float = 0.02
    run_kappa: float | None = None
    teacher_gap: float | None = None

    def met(self, df: pd.DataFrame) -> pd.Series:
        """Per run: the benchmark's per-run goals, and kappa when this set asks for it."""
        ok = df["goals_met"].astype(bool)
        if self.run_kappa is not None:
            kappa = df["contact_kappa"].astype(float)
            ok = ok & (kappa.isna() | kappa.ge(self.run_kappa))
        return ok


ISSUE9 = GoalSet("issue 9 (learned controllers)")
ISSUE19 = GoalSet("issue 19 (reference controller)", wide_share=0.85, preset_share=0.75, run_kappa=0.8)
ISSUE20 = GoalSet("issue 20 (student distilled from the reference)", teacher_gap=0.05)


def teacher_shares(folder: Path | None = None) -> dict[str, float]:
    """The reference's share of runs meeting the per-run goals, per wide-suite preset, from its card's CSV."""
    from saytap_eval.paths import policy_dir

    path = Path(folder or policy_dir() / "mpc") / "benchmark.csv"
    if not path.exists():
        return {}
    df = pd.read_csv(path)
    wide = df[df["suite"] == "wide"]
    return {str(k): float(v) for k, v in wide.groupby("dynamics")["goals_met"].mean().items()}


@dataclass(frozen=True)
class Goal:
    """One goal: where, what, the measured value in words, and whether it is met."""

    where: str
    goal: str
    measured: str
    met: bool


def _worst(by: pd.Series, low: bool) -> tuple[str, float]:
    by = by.dropna()
    if by.empty:  # nothing measured (rollouts shorter than the settling second): the goal is not met
        return "nothing measured", float("nan")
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


def wide_goals(df: pd.DataFrame, gs: GoalSet = ISSUE9) -> list[Goal]:
    """The wide suite's goals (nominal dynamics)."""
    where = "wide suite"
    met = gs.met(df)
    share = float(met.mean())
    fam_f, fam = _worst(met.groupby(df["family"], sort=False).mean(), low=True)
    straight = df[df["family"].isin(STRAIGHT_GAITS)]
    drift_f, drift = _worst(straight.groupby("family", sort=False)["heading_drift_deg"].apply(
        lambda s: s.abs().mean()), low=False)
    kappa = f" and kappa >= {gs.run_kappa:g}" if gs.run_kappa is not None else ""
    return [Goal(where, f">= {gs.wide_share:.0%} of runs meet the goals{kappa}", f"{share:.0%}", share >= gs.wide_share),
            Goal(where, f"no family below {gs.family_min:.0%}", f"lowest {fam:.0%} ({fam_f})", fam >= gs.family_min),
            Goal(where, "straight gaits: mean abs heading drift <= 10 deg", f"highest {drift:.1f} deg ({drift_f})",
                 drift <= 10.0)]


def preset_goals(df: pd.DataFrame, preset: str, gs: GoalSet = ISSUE9) -> list[Goal]:
    """A dynamics preset's goals on the wide suite."""
    where = f"wide suite, `{preset}`"
    share, falls = float(gs.met(df).mean()), float(df["fell"].astype(bool).mean())
    return [Goal(where, f">= {gs.preset_share:.0%} of runs meet the goals", f"{share:.0%}", share >= gs.preset_share),
            Goal(where, f"falls <= {gs.preset_falls:.0%}", f"{falls:.1%} ({int(df['fell'].astype(bool).sum())} of "
                 f"{len(df)})", falls <= gs.preset_falls)]


def all_goals(frames: dict[tuple[str, str], pd.DataFrame], gs: GoalSet = ISSUE9,
              teacher: dict[str, float] | None = None) -> list[Goal]:
    """Every goal of ``gs`` the given benchmark frames (keyed by suite and dynamics) can measure.

    ``teacher``: the teacher's wide-suite share per preset (``teacher_shares``), for ``gs.teacher_gap``.
    """
    out: list[Goal] = []
    if len(frames.get(("paper", "nominal"), ())):
        out += paper_goals(frames[("paper", "nominal")])
    if len(frames.get(("wide", "nominal"), ())):
        out += wide_goals(frames[("wide", "nominal")], gs)
        if gs.teacher_gap is not None:
            share = float(gs.met(frames[("wide", "nominal")]).mean())
            ref = (teacher or {}).get("nominal")
            out.append(Goal("wide suite", f"within {gs.teacher_gap * 100:.0f} points of the teacher (mpc)",
                            "teacher not measured (policy/mpc/benchmark.csv)" if ref is None
                            else f"{share:.0%} vs the teacher's {ref:.0%}",
                            ref is not None and share >= ref - gs.teacher_gap))
    for (suite, dyn), df in frames.items():
        if suite == "wide" and len(df):
            out += preset_goals(df, dyn, gs)
    return out


def markdown(goals: list[Goal]) -> str:
    """The goals as a table, met or not."""
    lines = ["| where | goal | measured | met |", "|---|---|---|---|"]
    lines += [f"| {g.where} | {g.goal} | {g.measured} | {'yes' if g.met else 'no'} |" for g in goals]
    met = sum(g.met for g in goals)
    return "\n".join(lines + ["", f"{met} of {len(goals)} goals met."])
