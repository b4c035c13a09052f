"""The envelope: cells of hand-made templates, the rule, the file's checks, and a declining rollout."""

import json

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.controllers import envelope as E

TROT = ["1001", "0110", "0110", "1001"]  # FL, FR, RL, RR: diagonal pairs, no flight
BOUND = ["1100", "1100", "0011", "0011"]  # fronts then rears, no flight
PRONK = ["1100"] * 4  # all four in step: half the cycle in flight
TRIPOD = ["1110", "0111", "1011", "0000"]  # RR never down


def test_cells_of_hand_made_templates():
    assert E.cell(Template.from_rows(TROT).pattern, 1.0) == E.Cell(1.0, False, "other")
    assert E.cell(Template.from_rows(PRONK).pattern, -0.5) == E.Cell(0.5, True, "pronk")
    assert E.cell(Template.from_rows(TRIPOD).pattern, 1.0) == E.Cell(1.0, False, "3legs")
    flight_trot = ["1000", "0010", "0010", "1000"]  # diagonal pairs with a flight between them
    assert E.cell(Template.from_rows(flight_trot).pattern, 0.0) == E.Cell(0.0, True, "other")
    assert E.Cell(1.0, True, "pronk").name == "1 m/s, flight, pronk"
    rears_up = ["1111", "1111", "0000", "0000"]  # two feet never down
    assert E.cell(Template.from_rows(rears_up).pattern, 0.0) == E.Cell(0.0, False, "2legs")


@pytest.mark.parametrize("v, band", [(0.0, 0.0), (0.2, 0.0), (0.25, 0.5), (-0.6, 0.5), (0.8, 1.0), (1.7, 1.0)])
def test_speed_bands_are_the_nearest_training_speed(v, band):
    assert E.speed_band(v) == band


def test_wilson_lower_bound():
    assert E.wilson_lower(0, 50) == 0.0
    assert E.wilson_lower(0, 0) == 0.0
    # 10 of 100: the 95% Wilson interval is [0.0552, 0.1744]
    assert E.wilson_lower(10, 100) == pytest.approx(0.0552, abs=1e-4)
    assert E.wilson_lower(1, 1) > E.wilson_lower(1, 2) > 0


def _counts():
    return {E.Cell(1.0, False, "3legs"): (20, 56), E.Cell(1.0, False, "other"): (5, 189),
            E.Cell(0.5, True, "pronk"): (1, 24), E.Cell(1.0, True, "pronk"): (11, 24)}


def test_the_rule_declines_only_cells_clearly_above_the_bound():
    # 5 / 189 (2.6%) is above 2% but not with confidence (lower bound 1.1%): walked
    assert E.declined_by_rule(_counts(), 0.02) == {E.Cell(1.0, False, "3legs"), E.Cell(1.0, True, "pronk")}
    assert E.declined_by_rule(_counts(), 0.5) == frozenset()


def test_declines_names_the_cell_and_a_stand_replaces_the_template():
    env = E.Envelope(_counts())
    pronk, trot = Template.from_rows(PRONK, 1.0), Template.from_rows(TROT, 1.0)
    assert env.declines(pronk) == "1 m/s, flight, pronk"
    assert env.declines(trot) is None
    assert env.declines(Template.from_rows(PRONK, 0.5)) is None
    assert env.declines(Template.from_rows(BOUND, 0.5)) == "0.5 m/s, no flight, other: no training draw"
    stand = E.stand_for(pronk)
    assert stand.T == pronk.T and stand.velocity == 0.0 and stand.pattern.all()


def test_a_cycle_outside_the_draws_lengths_is_declined_and_none_without_a_range():
    trot = Template.from_rows(TROT, 1.0)  # T 4, its cell has draws
    assert E.Envelope(_counts(), t_range=(4, 30)).declines(trot) is None
    assert E.Envelope(_counts(), t_range=(10, 30)).declines(trot) == "1 m/s, no flight, other: T 4 outside the draws' 10-30"
    assert E.Envelope(_counts()).declines(trot) is None  # lengths unknown: none declined for its length


def _weights(tmp_path):
    w = tmp_path / "policy.pt"
    w.write_bytes(b"weights")
    return w


def test_the_file_round_trips_beside_its_weights(tmp_path):
    w = _weights(tmp_path)
    env = E.Envelope(_counts(), weights_sha256=E.sha256(w), source={"draw_seed": 11}, check={"falls": 3},
                     t_range=(10, 30))
    env.write(tmp_path)
    back = E.beside(w)
    assert back == env and back.declined == env.declined
    assert E.beside(tmp_path / "other" / "policy.pt") is None


def test_other_weights_an_edited_list_and_a_newer_schema_are_refused(tmp_path):
    w = _weights(tmp_path)
    E.Envelope(_counts(), weights_sha256=E.sha256(w)).write(tmp_path)
    w.write_bytes(b"retrained")
    with pytest.raises(E.EnvelopeError, match="other weights"):
        E.beside(w)
    body = json.loads((tmp_path / E.FILE).read_text())
    with pytest.raises(E.EnvelopeError, match="do not follow from its counts"):
        E.from_dict(dict(body, declined=body["declined"] + ["0 m/s, no flight, other"]))
    with pytest.raises(E.EnvelopeError, match="schema_version 3"):
        E.from_dict(dict(body, schema_version=3))
    with pytest.raises(E.EnvelopeError, match="schema_version 1 .*write it again"):
        E.from_dict(dict(body, schema_version=1))
    row = {"speed": 0.7, "flight": True, "shape": "pronk", "one_foot_down": False, "falls": 1, "draws": 2}
    with pytest.raises(E.EnvelopeError, match="malformed"):
        E.from_dict(dict(body, counts=[row]))
    with pytest.raises(E.EnvelopeError, match="malformed.*t_range"):
        E.from_dict(dict(body, rule=dict(body["rule"], t_range=[30, 10])))
    (tmp_path / E.FILE).write_text("{not json")
    with pytest.raises(E.EnvelopeError, match="cannot be read as JSON"):
        E.read(tmp_path / E.FILE)


def test_a_reason_carries_its_ground():
    import pickle

    pronk, trot = Template.from_rows(PRONK, 1.0), Template.from_rows(TROT, 1.0)
    env = E.Envelope(_counts(), t_range=(10, 30))
    assert env.declines(pronk).ground == "falls"
    assert env.declines(trot).ground == "length"  # T 4
    assert env.declines(Template.from_rows(BOUND, 0.5)).ground == "unseen"
    assert set(E.GROUNDS) == {"falls", "unseen", "length", "novelty"}
    again = pickle.loads(pickle.dumps(env.declines(trot)))
    assert again == env.declines(trot) and again.ground == "length"
    with pytest.raises(ValueError, match="one of falls"):
        E.Decline("1 m/s, flight, pronk: something else", "else")


class _Declining:
    """ZeroPolicy that declines pronks: the rollout must walk those robots as a stand."""

    def __new__(cls):
        from saytap_eval.sim.controllers.base import ZeroPolicy

        class Declining(ZeroPolicy):
            def declines(self, t):
                return "pronk" if (t.pattern == t.pattern[0]).all() and not t.pattern.all() else None

        return Declining()


def test_a_declined_template_is_walked_as_a_stand_and_measured_against_what_was_asked():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.controllers.base import ZeroPolicy
    from saytap_eval.sim.rollout import simulate

    pronk, trot = Template.from_rows(PRONK, 0.5), Template.from_rows(TROT, 0.5)
    got = simulate([pronk, trot], _Declining(), seconds=1.0, seed=3)
    plain = simulate([pronk, trot], ZeroPolicy(), seconds=1.0, seed=3)
    assert [r.declined for r in got] == ["pronk", None]
    assert got[0].as_dict()["declined"] == "pronk" and plain[0].declined is None
    np.testing.assert_array_equal(got[0].desired, plain[0].desired)  # measured against the pronk asked for
    assert not got[0].fell and got[0].realized.mean() > 0.9  # it stood: feet down
    np.testing.assert_allclose(got[1].vx, plain[1].vx, atol=1e-9)  # the walked one is untouched
    again = simulate([pronk, trot], _Declining(), seconds=1.0, seed=3)
    assert [r.as_dict() for r in again] == [r.as_dict() for r in got]


def test_every_shipped_envelope_loads_for_its_weights_and_its_check_counts_add_up():
    from saytap_eval.paths import policy_dir

    shipped = sorted(policy_dir().glob(f"*/{E.FILE}"))
    for path in shipped:
        env = E.beside(path.with_name("policy.pt"))  # refused if the weights or the list do not match
        assert env.declined and env.source["command"].startswith("python -m saytap_eval.sim.benchmark.envelope")
        ck = env.check
        assert ck["falls_with_envelope"] <= ck["falls"] and ck["declined"] <= ck["draws"]
        assert sum(n for _, n in env.counts.values()) == 8 * env.source["draws_per_family"]


def test_a_clip_replays_a_declined_template_as_the_stand_the_closed_loop_walked():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.render.replay import replay
    from saytap_eval.sim.rollout import simulate

    pronk = Template.from_rows(PRONK, 0.5)
    measured = simulate([pronk], _Declining(), seconds=1.0, seed=3)[0]
    filmed = replay([pronk], _Declining(), seconds=1.0, seed=3)[0]
    assert measured.declined == "pronk" and filmed.status == measured.status == "ok"
    assert np.array_equal(filmed.realized, measured.realized)
    assert np.allclose(filmed.qpos[:measured.steps, :3], measured.pos, atol=1e-4)
