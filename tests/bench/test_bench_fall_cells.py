"""bench/fall_cells.py: the cells a template is counted by, the decline rule and its replay counts."""

from types import SimpleNamespace

import numpy as np
import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("fall_cells")


def test_a_template_s_cell_is_its_speed_flight_and_shape(mod):
    pronk = [[1, 1, 0, 0]] * 4
    three_legs = [[1, 1, 1, 0], [0, 0, 0, 0], [1, 0, 1, 1], [0, 1, 1, 1]]
    trot = [[1, 1, 0, 0], [0, 0, 1, 1], [0, 0, 1, 1], [1, 1, 0, 0]]
    assert mod.cell(pronk, -1.0) == (1.0, True, "pronk")
    assert mod.cell(three_legs, 0.5) == (0.5, False, "3legs")
    assert mod.cell(np.eye(4)[:, :2], 0.5) == (0.5, False, "2legs")  # RL and RR never down
    assert mod.cell(trot, 0.0) == (0.0, False, "other")
    assert mod.cell(np.ones((4, 6)), 0.0) == (0.0, False, "pronk")  # a stand's feet are in step too


def test_falls_are_counted_per_cell_and_the_rule_declines_the_cells_at_or_over_the_share(mod):
    from saytap_eval.language.template import Template

    pronk = Template(np.array([[1, 1, 0, 0]] * 4, dtype=np.uint8), 1.0)
    trot = Template(np.array([[1, 1, 0, 0], [0, 0, 1, 1], [0, 0, 1, 1], [1, 1, 0, 0]], dtype=np.uint8), 1.0)
    falls = mod.cell_falls([pronk, pronk, trot, trot, trot, trot], [True, False, True, False, False, False])
    assert falls == {(1.0, False, "other"): (1, 4), (1.0, True, "pronk"): (1, 2)}
    assert mod.declined_cells(falls, 0.5) == {(1.0, True, "pronk")}
    assert mod.declined_cells(falls, 0.25) == {(1.0, True, "pronk"), (1.0, False, "other")}
    assert mod.declined_cells(falls, 0.6) == set()


def _trial(rows, v, verdict, status, realized):
    sim = {"status": status, "realized_verdict": "correct" if realized else "incorrect"}
    return ("free", SimpleNamespace(template=rows, velocity=v, verdict=verdict, sim=sim))


def test_declined_trials_count_as_standing_not_realized_and_not_fallen(mod):
    pronk, trot = ["1100"] * 4, ["1100", "0011", "0011", "1100"]
    trials = [_trial(pronk, 1.0, "correct", "fell", False), _trial(pronk, 1.0, "correct", "ok", True),
              _trial(trot, 1.0, "correct", "ok", True), _trial(trot, 1.0, "correct", "fell", False),
              _trial(pronk, 1.0, "incorrect", "fell", False)]  # not accepted: never counted
    k = mod.replay_counts(trials, {(1.0, True, "pronk")})
    assert k == {"accepted": 4, "realized": 2, "falls": 2, "declined": 2, "realized_gated": 1, "falls_gated": 1}
    assert mod.replay_counts(trials, set())["falls_gated"] == 2


def test_cli_refuses_bad_counts_pairs_and_replays(mod, capsys, tmp_path):
    with pytest.raises(SystemExit):
        mod.main(["--draws", "0", "--teacher"])
    assert "--draws" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main([])
    assert "at least one --policy" in capsys.readouterr().err
    weights = tmp_path / "p.pt"
    weights.write_bytes(b"x")
    with pytest.raises(SystemExit):
        mod.main(["--policy", f"s={weights}", "--replay", f"s={tmp_path}"])
    assert "replayed run folder" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--policy", f"s={weights}", "--card", f"s={tmp_path}"])
    assert "a card's rows" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--policy", f"s={weights}", "--decline-above", "0"])
    assert "--decline-above" in capsys.readouterr().err


def test_a_policy_s_table_covers_every_draw(mod, capsys):
    pytest.importorskip("mujoco")
    pytest.importorskip("torch")
    from pathlib import Path

    v4 = Path(__file__).resolve().parents[2] / "policy" / "v4" / "policy.pt"
    assert mod.main(["--policy", f"v4={v4}", "--draws", "1", "--seconds", "0.2"]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("| ") and " m/s" in line]
    assert sum(int(r.split("|")[2].split("/")[1]) for r in rows) == len(mod.draws(1, 11)) == 8
    assert "| all | 0 / 8 |" in out  # 0.2 s from the standing start: nobody falls yet


def test_a_card_s_wide_runs_in_declined_cells_count_as_standing(mod, tmp_path):
    from saytap_eval.sim.benchmark.suites import wide_cases

    cases = {c.name: c for c in wide_cases(0) if c.velocity == 1.0 and c.family in ("PRONK", "TROT")}
    pronk, trot = cases["PRONK T=20 duty=0.5"], next(c for n, c in cases.items() if n.startswith("TROT"))
    head = "suite,dynamics,family,case,velocity,fell,goals_met\n"
    rows = [f"wide,nominal,{c.family},{c.name},{c.velocity},{fell},{met}\n"
            for c, fell, met in [(pronk, True, False), (pronk, False, True), (trot, False, True)]]
    csv = tmp_path / "benchmark.csv"
    csv.write_text(head + "".join(rows) + "paper,nominal,TROT,TROT,1.0,True,False\n")
    assert mod.cell(pronk.template.pattern, 1.0) == (1.0, True, "pronk")
    k = mod.card_counts(csv, {(1.0, True, "pronk")})
    assert k == {"nominal": {"runs": 3, "met": 2, "falls": 1, "declined": 2, "met_gated": 1, "falls_gated": 0}}
