"""The training distributions (issue 9): ``wide`` is valid for every family and seed, balanced, and
keeps the paper's generator reproducible."""

import json
from dataclasses import asdict, replace

import numpy as np
import pytest

from saytap_eval.language.checkers import run_checker
from saytap_eval.language.commands import get_command
from saytap_eval.language.constants import VELOCITIES
from saytap_eval.language.generator import generate
from saytap_eval.sim import patterns as wide


@pytest.mark.parametrize("family", wide.WIDE_FAMILIES)
def test_wide_templates_are_valid_for_every_family_and_seed(family):
    for seed in range(200):
        t = wide.sample(family, np.random.default_rng(seed))
        assert 10 <= t.T <= 30 or (family == "PAPER" and 12 <= t.T <= 28), (seed, t.T)
        assert t.velocity in VELOCITIES
        if family.startswith("STAND"):
            assert t.velocity == 0.0
        steppers = [row for row in t.pattern if 0 < row.sum() < t.T]
        if family not in ("STAND_STILL", "STAND_3LEGS", "PAPER"):
            assert len(steppers) >= 3, (family, seed, t.rows())


@pytest.mark.parametrize("family,command", [("TROT", 7), ("PACE", 8), ("BOUND", 6)])
def test_built_gaits_pass_their_in_place_checkers(family, command):
    cmd = get_command(command)
    for T in (10, 14, 20, 26, 30):
        duty = 0.3 if family == "BOUND" else 0.5
        t = wide.build(family, T, duty, 0.0)
        v = run_checker(cmd.checker, t, cmd.params)
        assert v.correct, (family, T, t.rows(), v.reason)


def test_three_legged_walk_holds_one_foot_up_and_limp_shortens_one_stance():
    for foot in range(4):
        t = wide.build("WALK_3LEGS", 24, 0.7, 0.5, foot=foot)
        assert t.pattern[foot].sum() == 0 and all(0 < t.pattern[i].sum() < 24 for i in range(4) if i != foot)
        limp = wide.build("LIMP", 24, 0.6, 0.5, foot=foot, limp_scale=0.5)
        sums = limp.pattern.sum(axis=1)
        assert sums[foot] < min(sums[i] for i in range(4) if i != foot)


def test_phase_pattern_places_offsets_and_duties():
    p = wide.phase_pattern(20, (0.0, 0.5, 0.5, 0.0), (0.5, 0.5, 0.5, 0.5))
    assert p[0].tolist() == [1] * 10 + [0] * 10 and p[1].tolist() == [0] * 10 + [1] * 10
    assert (p[0] == p[3]).all() and (p[1] == p[2]).all()


def test_paper_distribution_is_the_appendix_generator():
    for gait in wide.PAPER_FAMILIES:
        a, b = np.random.default_rng(3), np.random.default_rng(3)
        t = wide.draw("paper", gait, a)
        v = 0.0 if gait.startswith("STAND") else float(b.choice(VELOCITIES))
        assert t == generate(gait, b, v)


def test_unknown_distribution_names_the_choices():
    with pytest.raises(ValueError, match="paper, wide"):
        wide.families("narrow")


def test_env_keeps_wide_families_balanced():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.config import wide_config
    from saytap_eval.sim.env import A1Env

    env = A1Env(replace(wide_config(), num_envs=40))
    counts = np.bincount(env.gait, minlength=len(wide.WIDE_FAMILIES))
    assert counts.max() - counts.min() <= 1


def test_paper_share_weights_the_paper_family_and_is_wide_only():
    assert np.allclose(wide.family_weights("wide"), 1 / len(wide.WIDE_FAMILIES))
    w = wide.family_weights("wide", 0.4)
    assert w[wide.WIDE_FAMILIES.index("PAPER")] == 0.4 and np.isclose(w.sum(), 1.0)
    assert len(set(np.round(np.delete(w, wide.WIDE_FAMILIES.index("PAPER")), 12))) == 1
    from saytap_eval.sim.config import default_config, wide_config

    with pytest.raises(ValueError, match="wide distribution only"):
        replace(default_config(), paper_share=0.4)
    for bad in (0.0, 1.0, -0.1):
        with pytest.raises(ValueError, match="paper_share must be in"):
            replace(wide_config(), paper_share=bad)


def test_env_gives_the_paper_family_its_share():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.config import wide_config
    from saytap_eval.sim.env import A1Env

    # 90 robots: 6 per level for PAPER (0.4 / (0.6 / 9) = 6 times the others' 1), so the shares are exact
    env = A1Env(replace(wide_config(), num_envs=90, paper_share=0.4))
    counts = np.bincount(env.gait, minlength=len(wide.WIDE_FAMILIES))
    paper = counts[wide.WIDE_FAMILIES.index("PAPER")]
    others = np.delete(counts, wide.WIDE_FAMILIES.index("PAPER"))
    assert paper == 36 and list(others) == [6] * 9


def test_family_boost_multiplies_a_share_and_names_the_families_on_a_typo():
    base = wide.family_weights("wide", 0.4)
    w = wide.family_weights("wide", 0.4, (("BOUND", 3.0),))
    b = wide.WIDE_FAMILIES.index("BOUND")
    assert np.isclose(w.sum(), 1.0) and np.isclose(w[b], 3 * base[b] / (1 + 2 * base[b]))
    np.testing.assert_allclose(np.delete(w, b) / np.delete(base, b), 1 / (1 + 2 * base[b]))  # the others keep their ratios
    from saytap_eval.sim.config import sim_config_from, wide_config

    with pytest.raises(ValueError, match="no family 'BOUNDS'.*choose from BOUND, TROT"):
        wide.family_weights("wide", None, (("BOUNDS", 3.0),))
    for bad in (0.0, -1.0, wide.MAX_BOOST + 1, float("nan")):
        with pytest.raises(ValueError, match="factor must be in"):
            wide.family_weights("wide", None, (("BOUND", bad),))
    cfg = replace(wide_config(), family_boost=(("BOUND", 3.0),))
    assert sim_config_from(json.loads(json.dumps(asdict(cfg)))) == cfg  # a run's meta.json reads back


def test_env_gives_a_boosted_family_its_share():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.config import wide_config
    from saytap_eval.sim.env import A1Env

    # 12 robots, 10 families, BOUND x 3: BOUND takes 3 of them, every other family 1
    env = A1Env(replace(wide_config(), num_envs=12, family_boost=(("BOUND", 3.0),)))
    counts = np.bincount(env.gait, minlength=len(wide.WIDE_FAMILIES))
    b = wide.WIDE_FAMILIES.index("BOUND")
    assert counts[b] == 3 and set(np.delete(counts, b)) == {1}
    with pytest.raises(ValueError, match="no family 'HOP'"):  # refused when the environment is built
        A1Env(replace(wide_config(), num_envs=2, family_boost=(("HOP", 2.0),)))
