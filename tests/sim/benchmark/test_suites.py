"""Benchmark suites, the goals and tables of the controller benchmark, and the generated card (issue 8)."""

import numpy as np
import pandas as pd
import pytest

from saytap_eval.sim.benchmark import run as bench
from saytap_eval.sim.benchmark import suites
from saytap_eval.sim.benchmark.card import write_card


def test_wide_suite_covers_the_grid_and_the_extra_gaits():
    cs = suites.wide_cases(0)
    grid = {(c.family, c.T, c.duty, c.velocity) for c in cs if c.family in suites.MOVING}
    assert len(grid) == 3 * 5 * 3 * 5
    assert {c.T for c in cs if c.family == "TROT"} == {10, 14, 20, 26, 30}
    fams = {c.family for c in cs}
    assert {"EXAMPLE", "STAND_STILL", "STAND_3LEGS", "WALK", "PRONK", "WALK_3LEGS", "LIMP"} <= fams
    lifted = [c for c in cs if c.family == "STAND_3LEGS"]
    assert sorted(int(np.flatnonzero(c.template.pattern.sum(axis=1) == 0)[0]) for c in lifted) == [0, 1, 2, 3]
    # the duty is what the template holds: a trot at duty 0.4 keeps each foot down 40% of the cycle
    t = next(c for c in cs if c.name == "TROT T=20 duty=0.4" and c.velocity == 0.5).template
    assert t.pattern.mean(axis=1).tolist() == [0.4] * 4 and t.velocity == 0.5
    walk3 = next(c for c in cs if c.family == "WALK_3LEGS" and "RR up" in c.name).template
    assert walk3.pattern[3].sum() == 0 and all(walk3.pattern[i].any() for i in range(3))


def test_suites_are_deterministic_and_seeded_as_documented():
    a, b = suites.cases("wide", 2), suites.cases("wide", 2)
    assert [c.template for c in a] == [c.template for c in b]
    by_seed = [[c.template for c in a if c.seed == s] for s in (0, 1)]
    assert by_seed[0] == by_seed[1]  # wide: seeds change only the initial state
    p = suites.cases("paper", 2)
    assert [c.template for c in p if c.seed == 0] != [c.template for c in p if c.seed == 1]  # paper: new draws
    assert len([c for c in p if c.seed == 0]) == 20
    with pytest.raises(ValueError, match="paper, wide"):
        suites.cases("huge", 1)


def test_goals_need_agreement_velocity_and_no_fall(bench_frame):
    df = bench_frame([{}, {"contact_agreement": 0.89}, {"vx_error": 0.11}, {"vx_error": np.nan},
                 {"fell": True, "status": "fell", "fall_time_s": 3.0}])
    assert df["goals_met"].tolist() == [True, False, False, False, False]


def test_tables_by_family_and_T_show_chance_kappa_recalls_and_drift(bench_frame):
    df = bench_frame([{}, {"T": 30, "case": "TROT T=30 duty=0.5", "contact_agreement": 0.8, "contact_kappa": 0.6,
                      "heading_drift_deg": 10.0},
                 {"family": "STAND_STILL", "case": "STAND_STILL", "T": 26, "duty": np.nan, "chance_agreement": 1.0,
                  "contact_kappa": np.nan, "swing_recall": np.nan, "velocity": 0.0}])
    text = bench.benchmark_tables(df)
    assert "2 seed" not in text and "3 runs: 67% meet all goals" in text
    assert "| TROT | 50% | 0.875 | 0.500 | 0.750 |" in text  # by family: mean agreement, chance, kappa
    assert "| STAND_STILL | 100% | 0.950 | 1.000 | - |" in text  # kappa undefined on a stand
    assert "| 10 | 100% |" in text and "| 30 | 0% |" in text  # by T, stepping gaits only
    assert "| TROT | 50% | 0.875 | 0.500 | 0.750 | 0.950 | 0.950 | 0.050 | 7.0 | 0.20 | 0/2 |" in text
    row = bench.summary_row(df)
    assert row["goals_met"] == pytest.approx(2 / 3) and row["falls"] == 0


def test_card_is_generated_from_frames_and_keeps_the_learning_curve(tmp_path, bench_frame):
    pd.DataFrame({"env_steps": [1e5, 2e5], "step_reward": [0.01, 0.02], "contact_agreement": [0.6, 0.7],
                  "mean_episode_len": [300, 600]}).to_csv(tmp_path / "progress.csv", index=False)
    frames = {("paper", "nominal"): bench_frame([{"suite": "paper"}]), ("wide", "nominal"): bench_frame([{}, {"fell": True}]),
              ("wide", "damped"): bench_frame([{"dynamics": "damped", "contact_agreement": 0.7}])}
    card = write_card(tmp_path, frames, meta={"iterations": 3, "env_steps": 1000}, skipped={"menagerie": "no root"},
                      command="python -m saytap_eval.sim.benchmark.card X")
    text = card.read_text()
    assert "do not edit by hand" in text and "python -m saytap_eval.sim.benchmark.card X" in text
    assert "| wide | damped | 1 | 0% | 0.700 |" in text and "`menagerie` (no root)" in text
    assert "Suite `paper`, nominal dynamics" in text and "dynamics `damped` (by gait family)" in text
    assert "iterations: 3" in text and (tmp_path / "learning_curve.png").stat().st_size > 1000
    assert "### Goals of issue 9" in text and "| wide suite, `damped` | falls <= 2% | 0.0% (0 of 1) | yes |" in text
    rows = pd.read_csv(tmp_path / "benchmark.csv")
    assert len(rows) == 4 and set(rows["dynamics"]) == {"nominal", "damped"}
    assert len(pd.read_csv(tmp_path / "benchmark_summary.csv")) == 3


def test_card_reads_the_learning_curve_of_a_finetune_run_folder_inside_the_controllers(tmp_path, bench_frame):
    """A student's folder keeps its fine-tune's run folder as training/ (bench/student_pipeline.py)."""
    (tmp_path / "training").mkdir()
    pd.DataFrame({"env_steps": [1e5, 2e5], "step_reward": [0.01, 0.03], "contact_agreement": [0.6, 0.8],
                  "mean_episode_len": [300, 500]}).to_csv(tmp_path / "training" / "progress.csv", index=False)
    text = write_card(tmp_path, {("wide", "nominal"): bench_frame([{}])}, meta={"iterations": 2}).read_text()
    assert "no `progress.csv`" not in text and "contact agreement (stochastic policy) 0.700" in text
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000 and not (tmp_path / "progress.csv").exists()


def test_card_rebuilds_from_its_csv(tmp_path, monkeypatch, bench_frame):
    pytest.importorskip("torch")
    import torch

    from saytap_eval.sim.benchmark.card import main
    from saytap_eval.sim.controllers.policy import HIDDEN, build_mlp

    torch.save({"mlp": build_mlp().state_dict(), "hidden": list(HIDDEN), "meta": {"iterations": 7}}, tmp_path / "policy.pt")
    write_card(tmp_path, {("wide", "nominal"): bench_frame([{}])}, meta={})
    (tmp_path / "CARD.md").unlink()
    assert main([str(tmp_path), "--from-csv"]) == 0
    text = (tmp_path / "CARD.md").read_text()
    assert "iterations: 7" in text and "| wide | nominal | 1 | 100% |" in text and "no `progress.csv`" in text
    assert "Measured effect" not in text  # no ablation.md in the folder: no section
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    assert main([str(tmp_path), "--from-csv"]) == 0
    text = (tmp_path / "CARD.md").read_text()
    assert "Not run: `menagerie` (MENAGERIE_ROOT is not set)" in text
    # the command the card names is the rows' run (one seed, one suite, one preset), not the rebuild
    cmd = f"python -m saytap_eval.sim.benchmark.card {tmp_path} --seeds 1 --suites wide --dynamics nominal"
    assert f"regenerate with `{cmd}`" in text


def test_rerun_command_reads_seeds_suites_presets_and_horizon_from_the_rows(bench_frame, monkeypatch):
    from saytap_eval.sim.benchmark.card import available_presets, rerun_command

    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    frames = {(suite, d): bench_frame([{"seed": 0}, {"seed": 1}]) for suite in ("paper", "wide") for d in available_presets()[0]}
    assert rerun_command("F", frames, 10.0, compare="policy/v4") == (
        "python -m saytap_eval.sim.benchmark.card F --seeds 2 --compare policy/v4")
    one = {("wide", "damped"): bench_frame([{"seed": 0}])}
    assert rerun_command("F", one, 5.0, controller="mpc") == (
        "python -m saytap_eval.sim.benchmark.card F --controller mpc --seeds 1 --seconds 5 --suites wide --dynamics damped")


def test_card_shows_the_ablation_kept_beside_the_weights(tmp_path, bench_frame):
    table = "| variant | wide agreement |\n|---|---|\n| baseline (ref) | 0.8 |\n"
    (tmp_path / "ablation.md").write_text("Ablation: 2 iterations\n\n" + table)
    text = write_card(tmp_path, {("wide", "nominal"): bench_frame([{}])}, meta={}).read_text()
    assert "### Measured effect of the changes" in text and "| baseline (ref) | 0.8 |" in text


def test_bench_controller_cli_runs_a_suite(tmp_path, capsys):
    pytest.importorskip("mujoco")
    torch = pytest.importorskip("torch")
    from saytap_eval.cli.main import main
    from saytap_eval.sim.controllers.policy import HIDDEN, build_mlp

    mlp = build_mlp()
    for p in mlp.parameters():
        p.data.mul_(0.01)
    path = tmp_path / "policy.pt"
    torch.save({"mlp": mlp.state_dict(), "hidden": list(HIDDEN), "meta": {}}, path)
    out, csv = tmp_path / "bench.md", tmp_path / "bench.csv"
    assert main(["bench-controller", "--suite", "paper", "--seeds", "1", "--seconds", "1", "--policy", str(path),
                 "--out", str(out), "--csv", str(csv)]) == 0
    text = out.read_text()
    assert "Suite `paper`, dynamics `nominal`, 1 seed(s), 20 runs" in text and "all-feet-down" in text
    df = pd.read_csv(csv)
    assert len(df) == 20 and {"contact_kappa", "chance_agreement", "goals_met", "heading_drift_deg"} <= set(df.columns)
    assert main(["bench-controller", "--seeds", "0", "--policy", str(path)]) == 2


def test_card_lists_config_changes_per_family_curve_and_comparison(tmp_path, bench_frame):
    from dataclasses import asdict

    from saytap_eval.sim.config import PPOConfig, wide_config

    pd.DataFrame({"env_steps": [1e5, 2e5], "step_reward": [0.01, 0.02], "contact_agreement": [0.6, 0.7],
                  "mean_episode_len": [300, 600], "contact_bound": [0.5, 0.6], "contact_trot": [0.7, 0.8]}
                 ).to_csv(tmp_path / "progress.csv", index=False)
    other = tmp_path / "paper"
    other.mkdir()
    frames = {("wide", "nominal"): bench_frame([{}, {"fell": True}])}
    write_card(other, {("wide", "nominal"): bench_frame([{"fell": True}, {"fell": True}])}, meta={})
    meta = {"config": asdict(wide_config()), "ppo": asdict(PPOConfig(entropy_coef=0.003)),
            "init_from": {"checkpoint": "policy/paper/training/checkpoint.pt", "iterations": 1400, "env_steps": 17203200}}
    text = write_card(tmp_path, frames, meta=meta, compare=other).read_text()
    assert '`distribution`: `"wide"` (paper configuration: `"paper"`)' in text
    assert "`entropy_coef`: `0.003` (paper configuration: `0.01`)" in text and "iteration 1400" in text
    assert "| wide | nominal | 50% / 0% |" in text and "1/2 / 2/2" in text


def test_add_seeds_keeps_the_rows_it_has_and_refuses_holes_or_other_horizons(tmp_path, bench_frame):
    from saytap_eval.sim.benchmark.card import kept_rows

    def fail(msg):
        raise SystemExit(msg)

    rows = [{"seed": 0}, {"seed": 1}, {"seed": 0, "suite": "paper"}, {"seed": 1, "suite": "paper"}]
    bench_frame(rows).to_csv(tmp_path / "benchmark.csv", index=False)
    kept, first = kept_rows(tmp_path, 3, 10.0, ("paper", "wide"), ["nominal"], fail)
    assert first == 2 and {k: len(v) for k, v in kept.items()} == {("wide", "nominal"): 2, ("paper", "nominal"): 2}
    with pytest.raises(SystemExit, match="already has 2 seed"):
        kept_rows(tmp_path, 2, 10.0, ("paper", "wide"), ["nominal"], fail)
    with pytest.raises(SystemExit, match="not 5 s"):
        kept_rows(tmp_path, 3, 5.0, ("paper", "wide"), ["nominal"], fail)
    with pytest.raises(SystemExit, match=r"different seed counts per suite and preset \(\[0, 2\]\)"):
        kept_rows(tmp_path, 3, 10.0, ("wide",), ["nominal", "damped"], fail)
    bench_frame([{"seed": 0}, {"seed": 2}]).to_csv(tmp_path / "benchmark.csv", index=False)
    with pytest.raises(SystemExit, match=r"seeds \[0, 2\]"):
        kept_rows(tmp_path, 3, 10.0, ("wide",), ["nominal"], fail)
    with pytest.raises(SystemExit, match="does not exist"):
        kept_rows(tmp_path / "none", 3, 10.0, ("wide",), ["nominal"], fail)


def test_card_add_seeds_runs_only_the_missing_seed(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    torch = pytest.importorskip("torch")
    from saytap_eval.sim.benchmark import card
    from saytap_eval.sim.controllers.policy import HIDDEN, build_mlp

    torch.save({"mlp": build_mlp().state_dict(), "hidden": list(HIDDEN), "meta": {}}, tmp_path / "policy.pt")
    args = [str(tmp_path), "--suites", "paper", "--dynamics", "nominal", "--seconds", "0.2"]
    assert card.main(args + ["--seeds", "1"]) == 0
    seen = []
    real = card.run_suites
    monkeypatch.setattr(card, "run_suites", lambda *a, **k: seen.append(k["first_seed"]) or real(*a, **k))
    assert card.main(args + ["--seeds", "2", "--add-seeds"]) == 0
    df = pd.read_csv(tmp_path / "benchmark.csv")
    assert seen == [1] and sorted(df["seed"].unique()) == [0, 1] and len(df) == 40
    assert "Suite `paper`, dynamics `nominal`, 2 seed(s), 40 runs" in (tmp_path / "CARD.md").read_text()


def test_card_names_the_student_a_fine_tune_started_from(tmp_path, bench_frame):
    meta = {"iterations": 5, "init_from": {"student": "bench/students/dagger/training", "labels": 1234,
                                           "finetune": {"cloning_coef": 1.0}}}
    text = write_card(tmp_path, {("wide", "nominal"): bench_frame([{}])}, meta=meta).read_text()
    assert ("started from the student `bench/students/dagger/training` and fine-tuned by PPO with a cloning term on "
            "its 1,234 teacher labels") in text
    assert '"cloning_coef": 1.0' in text and "### Goals of issue 20" in text
    assert "fine-tuned by PPO with a cloning term (issue 20" in text and "PPO-trained" not in text
    meta["init_from"]["labels_from"] = "bench/students/redo/training"
    text = write_card(tmp_path, {("wide", "nominal"): bench_frame([{}])}, meta=meta).read_text()
    assert "cloning term on the 1,234 teacher labels of `bench/students/redo/training`" in text
