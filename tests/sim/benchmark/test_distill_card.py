"""The card's training part for a distilled controller, from a hand-made progress.csv."""

import pandas as pd
import pytest

pytest.importorskip("matplotlib")

from saytap_eval.sim.benchmark.distill_card import labels_section, training_section  # noqa: E402


def test_the_rounds_table_and_the_learning_curve(tmp_path):
    pd.DataFrame([dict(round=r, beta=b, labels=1000 * (r + 1), rollout_agreement=0.9, rollout_falls=3,
                       rollout_episodes=10, teacher_failures=0, fit_loss=0.5 - 0.1 * r, eval_agreement=0.6 + 0.1 * r,
                       eval_falls=0.5 - 0.2 * r, eval_trot=0.8, eval_bound=0.4, collect_s=10.0, fit_s=2.0,
                       wall_s=12.0 * (r + 1)) for r, b in enumerate((1.0, 0.5))]).to_csv(tmp_path / "progress.csv",
                                                                                    index=False)
    meta = {"rounds": 2, "labels": 2000, "distill": {"betas": [1.0, 0.5], "labels_per_round": 1000, "workers": 2,
                                                     "epochs": 8, "learning_rate": 0.001, "batch_size": 2048},
            "wall_s": 24.0, "machine": "x86_64, 2 cores", "torch_threads": 2}
    text = training_section(tmp_path, meta)
    assert "2 rounds, 2,000 teacher labels" in text
    assert "| 1 | 0.5 | 2,000 | 0.900 | 3 of 10 episodes | 0.400 | 0.700 | 30% | 10 | 2 |" in text
    assert (tmp_path / "learning_curve.png").stat().st_size > 1000


def test_a_warm_started_run_names_its_start(tmp_path):
    meta = {"rounds": 1, "labels": 10, "distill": {"betas": [0.0], "init_from": "a/policy.pt"}}
    assert "started from the student `a/policy.pt`" in training_section(tmp_path, meta)
    assert "started from" not in training_section(tmp_path, {"rounds": 1, "labels": 10, "distill": {"betas": [1.0]}})


def test_the_teachers_settings_are_on_the_card(tmp_path):
    d = {"betas": [0.0], "teacher_position": "standing", "teacher_heading": False, "teacher_mu": None,
         "teacher_latency": 0}
    text = training_section(tmp_path, {"rounds": 1, "labels": 10, "distill": d})
    # a run stored before teacher_set had the reference's params of its day: flights uncut
    assert "MPCParams changed from the reference's: `max_flight=0`, `narrow_long=0.85`" in text
    text = training_section(tmp_path, {"rounds": 1, "labels": 10,
                                       "distill": {**d, "teacher_mu": 0.3, "teacher_set": [["narrow_long", 0.95]]}})
    assert "friction 0.3;" in text
    changed = text.split("MPCParams changed from the reference's: ")[1].splitlines()[0]
    assert changed == "`max_flight=0`"  # its narrow_long 0.95 is today's reference's
    text = training_section(tmp_path, {"rounds": 1, "labels": 10, "distill": {
        **d, "teacher_set": [["narrow_long", 0.95], ["max_flight", 8]]}})
    assert "MPCParams changed from the reference's: none" in text  # today's reference exactly
    assert "targets for the step's first substep" in text  # stored before teacher_fit: the held target
    text = training_section(tmp_path, {"rounds": 1, "labels": 10, "distill": {**d, "teacher_fit": True}})
    assert "targets fitted to the reference's four per step" in text


def test_a_fine_tunes_card_draws_its_cloning_labels_rounds(tmp_path):
    labels, card = tmp_path / "dr2" / "training", tmp_path / "card"
    labels.mkdir(parents=True)
    card.mkdir()
    pd.DataFrame([dict(round=r, beta=0.0, labels=1000 * (r + 1), rollout_agreement=0.9, eval_agreement=0.9 + 0.01 * r,
                       eval_falls=0.05 / (r + 1), eval_trot=0.95, eval_walk=0.9) for r in range(2)]).to_csv(
        labels / "progress.csv", index=False)
    got = labels_section({"init_from": {"labels_from": str(labels)}}, card)
    assert got[0] == f"- cloning labels: `{labels}`, 2 DAgger rounds, 2,000 teacher labels; their student after the " \
                     "last round: agreement 0.910 on the quick draws, 2.5% of them fallen"
    assert (card / "labels_curve.png").stat().st_size > 1000
    assert labels_section({"init_from": {"student": "s"}}, card) == []  # its own labels: nothing more to draw
    assert "no per-round curve" in labels_section({"init_from": {"labels_from": str(tmp_path / "gone")}}, card)[0]
