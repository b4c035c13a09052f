"""Hard draws for DAgger (``sim/train/mining.py``, issue 20): the draws, their grouping, the screen."""

import numpy as np
import pytest

from saytap_eval.sim import patterns
from saytap_eval.sim.config import SimConfig
from saytap_eval.sim.train import mining


def test_draws_follow_the_family_shares_and_the_seed():
    sim = SimConfig(distribution="wide", paper_share=0.4, family_boost=(("BOUND", 3.0),))
    fams, temps = mining.draws_for(sim, 2000, seed=5)
    assert len(temps) == 2000 and set(fams) <= set(patterns.families("wide"))
    w = dict(zip(patterns.families("wide"), patterns.family_weights("wide", 0.4, (("BOUND", 3.0),))))
    for f in ("PAPER", "BOUND", "TROT"):
        assert abs(fams.count(f) / 2000 - w[f]) < 0.03
    again, temps2 = mining.draws_for(sim, 2000, seed=5)
    assert again == fams and all(np.array_equal(a.pattern, b.pattern) for a, b in zip(temps, temps2))
    assert mining.draws_for(sim, 50, seed=6)[0] != fams[:50]


def test_the_fallen_draws_are_grouped_and_small_groups_left_out():
    trot, bound = patterns.build("TROT", 20, 0.5, 0.5), patterns.build("BOUND", 20, 0.4, 1.0)
    fams = ["TROT"] * mining.MIN_POOL + ["BOUND"] * (mining.MIN_POOL - 1) + ["TROT"]
    temps = [trot] * mining.MIN_POOL + [bound] * (mining.MIN_POOL - 1) + [trot]
    fell = [True] * (2 * mining.MIN_POOL - 1) + [False]
    pool = mining.by_family(fams, temps, fell)
    assert list(pool) == ["TROT"] and len(pool["TROT"]) == mining.MIN_POOL  # BOUND has one too few
    assert mining.describe(pool) == f"TROT {mining.MIN_POOL}"
    assert mining.describe({}) == "none"
    assert mining.said(pool, 800) == f"the student fell on TROT {mining.MIN_POOL} of 800 screened draws"
    assert mining.said({}, 800, "stress") == "the student fell on none of 800 screened stress draws"


def test_the_screen_keeps_what_the_student_fell_on(tmp_path, monkeypatch):
    """The screen's own logic on its real draws, the student's rollout replaced by one in which
    every PRONK falls (a fake behind ``sim.rollout.rollout``'s interface: statuses per template)."""
    pytest.importorskip("torch")
    from saytap_eval.sim import rollout as ro
    from saytap_eval.sim.controllers import policy

    seen = {}

    def fake_rollout(templates, controller, seconds, seed):
        seen.update(n=len(templates), seconds=seconds)
        fams = mining.draws_for(sim, len(templates), seed=9)[0]
        return {"status": np.array(["fell" if f == "PRONK" else "ok" for f in fams])}

    monkeypatch.setattr(ro, "rollout", fake_rollout)
    monkeypatch.setattr(policy, "MLPPolicy", lambda path, envelope: path)  # its own falls: envelope=False
    sim = SimConfig(distribution="wide", paper_share=0.4, episode_steps=100)
    pool = mining.screen(tmp_path / "student.pt", sim, 200, seed=9)
    fams, temps = mining.draws_for(sim, 200, seed=9)
    assert seen == {"n": 200, "seconds": 2.0}  # one episode each
    assert list(pool) == ["PRONK"] and len(pool["PRONK"]) == fams.count("PRONK")
    pronks = [t for f, t in zip(fams, temps) if f == "PRONK"]
    assert all(np.array_equal(a.pattern, b.pattern) for a, b in zip(pool["PRONK"], pronks))


def test_stress_draws_hold_what_no_gait_generator_draws_and_follow_the_seed():
    from saytap_eval.sim.controllers.envelope import cell

    sim = SimConfig(distribution="wide", paper_share=0.4)
    fams, temps = mining.stress_draws(sim, 2000, seed=5)
    assert set(fams) <= set(patterns.families("wide"))
    Ts = [t.T for t in temps]
    assert min(Ts) == mining.STRESS_T[0] and max(Ts) == mining.STRESS_T[1]  # 45 lengths, 2000 draws
    cells = [cell(t.pattern, t.velocity) for t in temps]
    assert sum((t.pattern.sum(axis=0) == 1).any() for t in temps) > 1000  # a step with one foot down: most draws
    assert any(c.shape == "2legs" for c in cells) and any(c.flight and c.shape == "other" for c in cells)
    stands = [t for t in temps if t.pattern.all()]
    assert 0.07 < len(stands) / 2000 < 0.13 and any(t.velocity != 0 for t in stands)  # moving stands
    again = mining.stress_draws(sim, 2000, seed=5)[1]
    assert all(np.array_equal(a.pattern, b.pattern) and a.velocity == b.velocity for a, b in zip(temps, again))
    with pytest.raises(ValueError, match="mine_pool must be one of training, stress, got 'replay'"):
        mining.screen("unused.pt", sim, 10, seed=0, pool="replay")


@pytest.mark.parametrize("share, draws, says", [(1.5, 10, "mine_share must be a share"), (-0.1, 10, "mine_share"),
                                                (0.3, 0, "mine_draws must be"), (0.3, 2.5, "mine_draws"),
                                                (0.3, mining.MAX_DRAWS + 1, "mine_draws")])
def test_settings_out_of_range_are_refused(share, draws, says):
    with pytest.raises(ValueError, match=says):
        mining.check(share, draws)
    mining.check(0.0, 1)  # the edges are allowed
    mining.check(1.0, mining.MAX_DRAWS)


def test_a_pool_that_is_not_one_of_the_pools_is_refused():
    with pytest.raises(ValueError, match="mine_pool must be one of training, stress, got 'replay'"):
        mining.check(0.3, 10, "replay")
    for pool in mining.POOLS:
        mining.check(0.3, 10, pool)
