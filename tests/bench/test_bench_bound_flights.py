"""bench/bound_flights.py: the longest flight of a pattern, the draws, the table row and the CLI's checks."""

import numpy as np
import pytest


@pytest.fixture
def mod(bench_script):
    return bench_script("bound_flights")


def _pattern(*rows):
    return np.array([[int(c) for c in r] for r in rows], dtype=np.uint8)


def test_longest_flight_reads_the_cycle_as_a_loop(mod):
    bound = _pattern("1100000000", "1100000000", "0011000000", "0011000000")  # columns 4-9 in the air
    assert mod.longest_flight(bound) == 6
    wrapped = _pattern("0001100000", "0001100000", "0000011000", "0000011000")  # 7-9 then 0-2: one flight of 6
    assert mod.longest_flight(wrapped) == 6
    assert mod.longest_flight(_pattern("1111", "1111", "1111", "1111")) == 0
    assert mod.longest_flight(_pattern("0000", "0000", "0000", "0000")) == 4


def test_draws_are_seeded_training_bounds(mod):
    a, b = mod.draws(20, 3), mod.draws(20, 3)
    assert [t.pattern.tolist() for t in a] == [t.pattern.tolist() for t in b]
    assert all(10 <= t.pattern.shape[1] <= 30 for t in a)
    assert [t.pattern.tolist() for t in mod.draws(20, 4)] != [t.pattern.tolist() for t in a]


def test_close_pairs_stay_in_their_corner(mod):
    ts = mod.close_pairs(60, 1)
    assert [t.pattern.tolist() for t in ts] == [t.pattern.tolist() for t in mod.close_pairs(60, 1)]
    assert all(22 <= t.T <= 28 and t.velocity in (1.0, -1.0, 0.5) for t in ts)
    for t in ts:
        front, rear = t.pattern[0], t.pattern[2]
        assert 0.29 <= front.mean() <= 0.41 and np.array_equal(t.pattern[0], t.pattern[1])
        lag = next(k for k in range(t.T) if np.array_equal(np.roll(front, k), rear))
        assert lag <= round(0.25 * t.T) + 1  # the rear pair a quarter cycle behind at most


def test_falls_by_velocity_fastest_forward_first(mod):
    line = mod.by_velocity("x", np.array([True, False, True, True]), np.array([1.0, 1.0, -1.0, 0.5]))
    assert line == "- x: falls by velocity: +1 m/s 1 of 2, +0.5 m/s 1 of 1, -1 m/s 1 of 1"


def test_row_counts_falls_per_group(mod):
    fell = np.array([True, False, True, False])
    agreement = np.array([0.2, 0.8, 0.5, 0.9])
    long_, fast = np.array([True, True, False, False]), np.array([True, False, False, False])
    assert mod.row("x", fell, agreement, long_, fast) == "| x | 1 of 2 | 1 of 1 | 0.500 | 1 of 2 | 0.700 |"


def test_cli_needs_a_controller_and_sane_counts(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main([])
    assert "--policy" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--reference", "--draws", "0"])
    assert "--draws" in capsys.readouterr().err


def test_cli_walks_the_draws_with_a_policy(mod, capsys):
    pytest.importorskip("mujoco")
    pytest.importorskip("torch")
    assert mod.main(["--policy", "v4=policy/v4/policy.pt", "--draws", "3", "--long", "2"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("3 training-draw bounds (seed 5)") and "| v4 | " in out
    cells = next(line for line in out.splitlines() if line.startswith("| v4 |")).split("|")[2:-1]
    assert len(cells) == 5  # two shares and an agreement per group
