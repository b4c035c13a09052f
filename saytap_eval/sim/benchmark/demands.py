"""What a contact pattern asks of the body, from the pattern alone: flight, support and load.

A reference card names the templates of each family that misses its goals and says what they
demand (issue 19: "a pattern can be physically unwalkable: say which and by what measure"):

- **flight**: the longest stretch of the cycle with no foot down (cyclic). A ballistic flight of
  t seconds needs a vertical take-off speed of g t / 2 and rises g t^2 / 8 (the trunk must also
  be caught again from that speed).
- **thin support**: the share of the cycle with at most one foot down (no support polygon: only
  momentum keeps the trunk up) and with exactly two (a line).
- **load**: the mean vertical force each down foot must give for the feet together to carry the
  robot's weight over a cycle, m g T / (foot-steps down), beside the reference's normal-force bound.

These are measures of the pattern, not verdicts: the card shows them beside what the reference
did. The A1's mass is the reference model's (``SRBParams.mass``, legs included).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ

GRAVITY = 9.81
A1_MASS_KG = 12.453
"""The A1's total mass, legs included (the reference's single rigid body, ``mpc/srb.py``)."""
F_MAX_N = 160.0
"""The reference's normal-force bound per stance foot (``mpc/srb.py``)."""


@dataclass(frozen=True)
class Demands:
    flight_s: float
    takeoff_mps: float
    apex_m: float
    one_foot_or_none: float
    two_feet: float
    load_n: float

    def describe(self) -> str:
        parts = []
        if self.flight_s > 0:
            parts.append(f"{self.flight_s:.2f} s flight (take-off {self.takeoff_mps:.2f} m/s, apex {100 * self.apex_m:.0f} cm)")
        if self.one_foot_or_none > 0:
            parts.append(f"{self.one_foot_or_none:.0%} of the cycle on one foot or none")
        if self.two_feet > 0:
            parts.append(f"{self.two_feet:.0%} on two")
        load = f"{self.load_n:.0f} N per down foot" if np.isfinite(self.load_n) else "no foot ever down"
        parts.append(f"{load} (bound {F_MAX_N:.0f} N)")
        return "; ".join(parts)


def longest_cyclic_run(mask: np.ndarray) -> int:
    """Longest run of True in a cyclic 1-D mask (the whole length if all True)."""
    mask = np.asarray(mask, dtype=bool)
    if mask.all():
        return len(mask)
    best = run = 0
    for v in np.concatenate([mask, mask]):  # twice round: a run may wrap past the end
        run = run + 1 if v else 0
        best = max(best, run)
    return min(best, len(mask))


def demands(pattern: np.ndarray, mass: float = A1_MASS_KG, hz: float = CONTROL_HZ) -> Demands:
    """The demands of a (4, T) 0/1 pattern played at ``hz`` columns a second."""
    p = np.asarray(pattern, dtype=bool)
    down = p.sum(axis=0)
    flight = longest_cyclic_run(down == 0) / hz
    foot_steps = int(p.sum())
    load = mass * GRAVITY * p.shape[1] / foot_steps if foot_steps else float("inf")
    return Demands(flight_s=flight, takeoff_mps=GRAVITY * flight / 2, apex_m=GRAVITY * flight ** 2 / 8,
                   one_foot_or_none=float((down <= 1).mean()), two_feet=float((down == 2).mean()), load_n=load)


def shortfalls(frames: dict, paper_agreement: float = 0.9, family_share: float = 0.6, limit: int = 12) -> str:
    """A card section: each nominal family below its goal (paper suite: mean agreement below
    ``paper_agreement``; wide suite: fewer than ``family_share`` of runs meeting the goals), its
    failing runs' templates and what they demand. Empty when every family meets its goal."""

    from saytap_eval.sim.benchmark.suites import cases

    def templates_of(suite, df):
        return {(c.seed, c.name, float(c.template.velocity)): c.template for c in cases(suite, int(df["seed"].max()) + 1)}

    nominal = {s: df for s in ("paper", "wide") if (df := frames.get((s, "nominal"))) is not None and len(df)}
    by_suite = {s: templates_of(s, df) for s, df in nominal.items()}  # regenerated once per suite
    # the longest flight among the runs of each family that do meet the goals: the measured boundary
    walked: dict[str, float] = {}
    for suite, df in nominal.items():
        ts = by_suite[suite]
        for r in df[df["goals_met"].astype(bool)].itertuples():
            t = ts.get((int(r.seed), r.case, float(r.velocity)))
            if t is not None:
                walked[r.family] = max(walked.get(r.family, 0.0), demands(t.pattern).flight_s)
    lines = []
    for suite, df in nominal.items():
        fam = df.groupby("family", sort=False)
        low = fam["contact_agreement"].mean() < paper_agreement if suite == "paper" else fam["goals_met"].mean() < family_share
        bad = [f for f, is_low in low.items() if is_low]
        if not bad:
            continue
        templates = by_suite[suite]
        for f in bad:
            rows = df[(df["family"] == f) & ~df["goals_met"].astype(bool)]
            measure = (f"mean agreement {fam['contact_agreement'].mean()[f]:.3f}" if suite == "paper"
                       else f"{fam['goals_met'].mean()[f]:.0%} of runs meet the goals")
            lines += [f"**{f}** (suite `{suite}`: {measure}; {int(rows['fell'].astype(bool).sum())} of "
                      f"{int((df['family'] == f).sum())} runs fall):", "",
                      "| template | T | v (m/s) | seed | agreement | fell at (s) | what the pattern demands |",
                      "|---|---|---|---|---|---|---|"]
            for r in rows.head(limit).itertuples():
                t = templates.get((int(r.seed), r.case, float(r.velocity)))
                what = demands(t.pattern).describe() if t is not None else "-"
                fell = "-" if r.fall_time_s != r.fall_time_s else f"{float(r.fall_time_s):.2f}"
                lines.append(f"| {r.case} | {r.T} | {r.velocity:g} | {r.seed} | {r.contact_agreement:.3f} | {fell} | {what} |")
            if len(rows) > limit:
                lines.append(f"| ... {len(rows) - limit} more | | | | | | |")
            if f in walked:
                lines += ["", f"The {f} runs that meet the goals (either suite) have at most {walked[f]:.2f} s of flight."]
            lines.append("")
    if not lines:
        return ""
    return "\n".join(["### Where a family misses its goal, and what its templates demand", "",
                      "Measures of the pattern alone (`saytap_eval/sim/benchmark/demands.py`): the longest "
                      "flight with the take-off speed and apex it needs, the share of the cycle on one foot or "
                      "none (no support polygon) and on two (a line), and the mean vertical force each down foot "
                      "must give to carry the weight over a cycle. They say what is asked, not that it is "
                      "impossible: a pattern the reference does not walk is beyond what it realizes (a single "
                      "rigid body that knows neither the legs' reach nor their torque limits, 16 steps of "
                      "preview), not shown to be unwalkable.", ""] + lines)
