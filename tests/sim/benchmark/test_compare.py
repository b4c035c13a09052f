"""A card beside another: paired by run, with McNemar's exact p (saytap_eval/sim/benchmark/compare.py)."""

import numpy as np
import pandas as pd
import pytest

from saytap_eval.sim.benchmark.card import write_card
from saytap_eval.sim.benchmark.compare import comparison, paired


def _runs(bench_frame, met):
    """One row per bool of ``met``: distinct cases (T 10, 11, ...), goals met or missed by the agreement."""
    return bench_frame([{"T": 10 + i, "case": f"TROT T={10 + i} duty=0.5", "contact_agreement": 0.95 if m else 0.5}
                        for i, m in enumerate(met)])


def test_pairs_runs_by_case_not_by_row_order(bench_frame):
    this = _runs(bench_frame, [True, True, True, False])
    that = _runs(bench_frame, [True, False, False, True]).iloc[::-1]  # another order: the same runs
    got = paired(this, that)
    assert got == {"only_this": 2, "only_that": 1, "both": 1, "neither": 0, "p": 1.0}


def test_p_is_the_exact_mcnemar_of_the_discordant_runs(bench_frame):
    this, that = _runs(bench_frame, [True] * 8), _runs(bench_frame, [False] * 8)
    got = paired(this, that)
    assert (got["only_this"], got["only_that"]) == (8, 0)
    assert got["p"] == pytest.approx(2 / 2 ** 8)  # two-sided: 2 x P[X <= 0], X ~ Binomial(8, 1/2)


def test_equal_cases_pair_by_position_and_nan_durations_match(bench_frame):
    # the paper suite can hold one case twice in a seed; a stand has no duty
    rows = [{"case": "STAND_STILL", "family": "STAND_STILL", "duty": np.nan, "velocity": 0.0}] * 2
    this, that = bench_frame(rows), bench_frame(rows)
    this.loc[1, "goals_met"] = False
    assert paired(this, that) == {"only_this": 0, "only_that": 1, "both": 1, "neither": 0, "p": 1.0}


def test_a_csv_round_trip_names_runs_alike(bench_frame, tmp_path):
    this = _runs(bench_frame, [True, False])
    this.to_csv(tmp_path / "b.csv", index=False)
    that = pd.read_csv(tmp_path / "b.csv")
    that["T"] = that["T"].astype(float)  # a column with a gap reads back as float
    assert paired(this, that)["both"] == 1


def test_other_runs_are_not_paired(bench_frame):
    this = _runs(bench_frame, [True, True])
    assert paired(this, _runs(bench_frame, [True])) is None
    other_seed = _runs(bench_frame, [True, True]).assign(seed=1)
    assert paired(this, other_seed) is None


def test_card_comparison_shows_counts_and_p_or_a_dash(bench_frame, tmp_path):
    other = tmp_path / "other"
    write_card(other, {("wide", "nominal"): _runs(bench_frame, [False] * 6),
                       ("wide", "damped"): _runs(bench_frame, [False]).assign(dynamics="damped")}, meta={})
    frames = {("wide", "nominal"): _runs(bench_frame, [True] * 6),
              ("wide", "damped"): _runs(bench_frame, [True, True]).assign(dynamics="damped")}
    text = comparison(frames, other)
    assert "| wide | nominal | 100% / 0% | 6 / 0 | 0.0312 |" in text
    assert "| wide | damped | 100% / 0% | - | - |" in text  # 2 runs against 1: no pairing
    assert comparison(frames, tmp_path / "missing") == ""
    (other / "benchmark.csv").unlink()  # a summary alone: shares only
    assert "| wide | nominal | 100% / 0% | - | - |" in comparison(frames, other)
