"""bench/teacher_suite.py: a card's rows are matched case by case, the table counts, bad options exit 2."""

import pandas as pd
import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("teacher_suite")


def walked(rows):
    return pd.DataFrame([{"family": f, "case": c, "velocity": v, "met": m, "fell": fl, "contact_agreement": a}
                         for f, c, v, m, fl, a in rows])


def test_a_cards_rows_are_taken_case_by_case_in_order(mod, tmp_path):
    like = walked([("BOUND", "B26", 0.5, True, False, 0.9), ("BOUND", "B26", 0.5, False, True, 0.5),
                   ("TROT", "T20", 0.0, True, False, 1.0)])
    card = pd.DataFrame({"suite": ["wide"] * 4 + ["paper"], "dynamics": "nominal", "seed": [0, 0, 0, 0, 0],
                         "case": ["T20", "B26", "B26", "B26", "B26"], "velocity": [0.0, 0.5, 0.5, 1.0, 0.5],
                         "goals_met": [True, False, True, True, True], "fell": [False, True, False, False, False],
                         "contact_agreement": [0.95, 0.4, 0.92, 0.9, 0.9], "family": ["TROT"] + ["BOUND"] * 4})
    card.to_csv(tmp_path / "benchmark.csv", index=False)
    got = mod.stored_rows(tmp_path / "benchmark.csv", like, "wide", "nominal", 0)
    assert got.case.tolist() == ["B26", "B26", "T20"] and got.met.tolist() == [False, True, True]
    with pytest.raises(ValueError, match="no wide row for T20 at 0.5"):
        mod.stored_rows(tmp_path / "benchmark.csv", walked([("TROT", "T20", 0.5, True, False, 1.0)]), "wide", "nominal", 0)
    paper = mod.stored_rows(tmp_path / "benchmark.csv", walked([("BOUND", "B26", 0.5, True, False, 0.9)]), "paper",
                            "nominal", 0)
    assert paper.met.tolist() == [True] and paper.suite.tolist() == ["paper"]


def test_the_table_counts_goals_falls_and_agreement_per_family(mod):
    a = walked([("BOUND", "B", 0.5, True, False, 0.9), ("BOUND", "B", 0.5, False, True, 0.5),
                ("TROT", "T", 0.0, True, False, 1.0)])
    b = a.assign(met=[True, True, True], fell=[False, False, False])
    text = mod.table({"teacher": a, "reference": b})
    assert "| BOUND | 2 | 50% / 1 / 0.700 | 100% / 0 / 0.700 |" in text
    assert "| all | 3 | 67% / 1 / 0.800 | 100% / 0 / 0.800 |" in text


def test_a_bad_compare_exits_2_before_any_simulation(bench_refuses):
    err = bench_refuses("teacher_suite", "teacher_rows", ["--compare", "ref"])
    assert "--compare ref: expected NAME=BENCHMARK_CSV" in err  # the teacher's options: test_bench_teacher_falls.py
