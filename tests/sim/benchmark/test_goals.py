"""Issue 9's goals, checked on hand-made benchmark rows (saytap_eval/sim/goals.py)."""

import math

import pandas as pd

from saytap_eval.sim.benchmark.goals import all_goals, markdown, paper_goals, preset_goals, wide_goals


def _runs(family, n, agreement=0.95, kappa=0.9, vx_error=0.05, drift=2.0, fell=False, met=True):
    return [dict(family=family, contact_agreement=agreement, contact_kappa=kappa, vx_error=vx_error,
                 heading_drift_deg=drift, fell=fell, goals_met=met) for _ in range(n)]


def test_paper_goals_name_the_worst_family_and_leave_stands_out_of_kappa():
    df = pd.DataFrame(_runs("TROT", 4) + _runs("BOUND", 4, agreement=0.85, vx_error=0.12)
                      + _runs("STAND_STILL", 2, kappa=math.nan))
    g = {x.goal: x for x in paper_goals(df)}
    assert not g["every family: agreement >= 0.9"].met and "0.850 (BOUND)" in g["every family: agreement >= 0.9"].measured
    assert g["every family: kappa >= 0.8"].met and "0.900" in g["every family: kappa >= 0.8"].measured
    assert not g["every family: mean vx error <= 0.1 m/s"].met and "BOUND" in g["every family: mean vx error <= 0.1 m/s"].measured
    assert g["no falls"].met
    df.loc[0, "fell"] = True
    assert not {x.goal: x for x in paper_goals(df)}["no falls"].met


def test_wide_goals_share_families_and_heading_drift_on_straight_gaits_only():
    df = pd.DataFrame(_runs("TROT", 8) + _runs("PACE", 2, met=False) + _runs("LIMP", 2, drift=40.0))
    g = {x.goal: x for x in wide_goals(df)}
    assert g[">= 80% of runs meet the goals"].measured == "83%" and g[">= 80% of runs meet the goals"].met
    assert not g["no family below 60%"].met and "0% (PACE)" in g["no family below 60%"].measured
    drift = g["straight gaits: mean abs heading drift <= 10 deg"]
    assert drift.met and "2.0 deg" in drift.measured  # the limp may turn
    df.loc[0, "heading_drift_deg"] = -70.0  # a mean of absolute values: -70 and seven 2s give 10.5
    assert not {x.goal: x for x in wide_goals(df)}["straight gaits: mean abs heading drift <= 10 deg"].met


def test_preset_goals_and_the_table():
    df = pd.DataFrame(_runs("TROT", 98) + _runs("TROT", 2, fell=True, met=False))
    g = preset_goals(df, "push")
    assert [x.met for x in g] == [True, True] and g[1].measured == "2.0% (2 of 100)"
    frames = {("paper", "nominal"): pd.DataFrame(_runs("TROT", 2)), ("wide", "nominal"): df, ("wide", "push"): df}
    goals = all_goals(frames)
    assert [x.where for x in goals].count("wide suite, `push`") == 2 and len(goals) == 4 + 3 + 2 + 2
    text = markdown(goals)
    assert text.count("\n| ") == len(goals) and f"{sum(x.met for x in goals)} of {len(goals)} goals met." in text
    assert all(line.count("|") == 5 for line in text.splitlines() if line.startswith("|"))  # no stray pipes


def test_a_distilled_student_is_measured_against_its_teacher(tmp_path):
    from saytap_eval.sim.benchmark.goals import ISSUE20, teacher_shares

    df = pd.DataFrame(_runs("TROT", 8) + _runs("PACE", 2, met=False))  # 80% meet the goals
    frames = {("wide", "nominal"): df}
    gap = [g for g in all_goals(frames, ISSUE20, teacher={"nominal": 0.84}) if "teacher" in g.goal]
    assert len(gap) == 1 and gap[0].met and gap[0].measured == "80% vs the teacher's 84%"
    assert not [g for g in all_goals(frames, ISSUE20, teacher={"nominal": 0.9}) if "teacher" in g.goal][0].met
    missing = [g for g in all_goals(frames, ISSUE20) if "teacher" in g.goal][0]
    assert not missing.met and "not measured" in missing.measured
    assert not [g for g in all_goals(frames) if "teacher" in g.goal]  # the learned controllers' set has no such goal
    pd.DataFrame([dict(suite="wide", dynamics="nominal", goals_met=True), dict(suite="wide", dynamics="nominal",
                  goals_met=False), dict(suite="paper", dynamics="nominal", goals_met=False)]).to_csv(
        tmp_path / "benchmark.csv", index=False)
    assert teacher_shares(tmp_path) == {"nominal": 0.5}
