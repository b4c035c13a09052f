"""What a pattern demands (flight, support, load) and the reference card's shortfall section, on
hand-made patterns and frames."""

import numpy as np
import pandas as pd
import pytest

from saytap_eval.sim.benchmark import demands as D
from saytap_eval.sim.benchmark import run as bench
from saytap_eval.sim.benchmark.suites import cases
from saytap_eval.sim.patterns import build


def test_cyclic_runs_wrap_past_the_end():
    assert D.longest_cyclic_run([1, 0, 0, 1, 1]) == 3
    assert D.longest_cyclic_run([0, 0, 0]) == 0 and D.longest_cyclic_run([1, 1]) == 2


def test_a_trot_has_no_flight_and_a_line_of_support():
    d = D.demands(build("TROT", 10, 0.5, 0.5).pattern)
    assert d.flight_s == 0 and d.one_foot_or_none == 0 and d.two_feet == 1.0
    assert d.load_n == pytest.approx(D.A1_MASS_KG * D.GRAVITY / 2)
    assert "flight" not in d.describe() and "on two" in d.describe()


def test_a_hand_made_flight_is_measured_as_ballistic():
    p = np.zeros((4, 20), dtype=np.uint8)
    p[:, :10] = 1  # all four down for 0.2 s, then 0.2 s in the air
    d = D.demands(p)
    assert d.flight_s == pytest.approx(0.2) and d.takeoff_mps == pytest.approx(0.981)
    assert d.apex_m == pytest.approx(9.81 * 0.04 / 8) and d.one_foot_or_none == 0.5
    assert d.load_n == pytest.approx(D.A1_MASS_KG * D.GRAVITY / 2)  # 4 feet for half the cycle
    assert D.demands(np.zeros((4, 5))).describe().endswith("no foot ever down (bound 160 N)")


def test_the_card_section_names_the_failing_family_and_the_flight_of_the_ones_that_pass():
    paper = cases("paper", 1)
    rows = []
    for c in paper:
        bound = c.family == "BOUND"
        rows.append(dict(suite="paper", dynamics="nominal", family=c.family, case=c.name, T=c.T, duty=c.duty,
                         velocity=float(c.template.velocity), seed=0, seconds=10.0,
                         contact_agreement=0.05 if bound else 0.97, chance_agreement=0.5, contact_kappa=0.9,
                         stance_recall=0.95, swing_recall=0.95, mean_vx=0.0, vx_error=0.0, heading_drift_deg=0.0,
                         lateral_drift_m=0.0, fall_time_s=0.5 if bound else np.nan, steps=500, fell=bound,
                         status="fell" if bound else "ok"))
    df = pd.DataFrame(rows)
    df["goals_met"] = bench.goals_met(df)
    text = D.shortfalls({("paper", "nominal"): df})
    assert "**BOUND** (suite `paper`: mean agreement 0.050; 5 of 5 runs fall)" in text
    assert "s flight (take-off" in text and "| 0.50 |" in text and "TROT" not in text.split("**BOUND**")[1]
    assert D.shortfalls({("paper", "nominal"): df.assign(contact_agreement=0.97)}) == ""
