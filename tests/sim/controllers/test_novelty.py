"""The distance to the nearest training draw (``controllers/novelty.py``) on hand-made patterns, and the
envelope's novelty ground: declined past the threshold, kept in the file, refused when malformed."""

import json

import numpy as np
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.controllers import envelope as E
from saytap_eval.sim.controllers import novelty as N

TROT = ["1100", "0011", "0011", "1100"]  # FL, FR, RL, RR
PACE = ["1100", "0011", "1100", "0011"]


def _store(*templates):
    return (np.stack([N.grid(t.pattern) for t in templates]),
            np.array([E.speed_band(t.velocity) for t in templates], dtype=float))


def test_a_draw_is_at_distance_0_at_any_phase_and_length():
    trot = Template.from_rows(TROT, 1.0)
    grids, bands = _store(trot)
    shifted = Template.from_rows([r[1:] + r[:1] for r in TROT], 1.0)  # another cycle start
    longer = Template.from_rows(["".join(ch * 3 for ch in r) for r in TROT], 1.0)
    assert N.nearest(trot, grids, bands, 1.0) == 0.0
    assert N.nearest(shifted, grids, bands, 1.0) == 0.0
    assert longer.T == 12 and N.nearest(longer, grids, bands, 1.0) == 0.0  # the same cycle, 3x as many steps
    twice = Template.from_rows([r * 2 for r in TROT], 1.0)  # two strides written in one cycle
    assert N.period(twice.pattern).shape == (4, 4) and N.nearest(twice, grids, bands, 1.0) == 0.0
    assert N.period(np.ones((4, 6))).shape == (4, 1)


def test_the_distance_is_the_share_of_cells_that_differ_at_the_best_shift():
    grids, bands = _store(Template.from_rows(TROT, 1.0))
    # a pace differs from a trot in the two rear feet, half the cycle each: 2 rows x 1/2 of 4 rows
    assert N.nearest(Template.from_rows(PACE, 1.0), grids, bands, 1.0) == pytest.approx(0.5)
    stand = Template.from_rows(["1111"] * 4, 1.0)
    assert N.nearest(stand, grids, bands, 1.0) == pytest.approx(0.5)
    assert N.nearest(stand, grids, bands, 0.5) == 1.0  # no draw of that band


def test_grids_pack_and_unpack_exactly():
    g = N.grid(Template.from_rows(PACE, 0.5).pattern)
    assert N.unpack(N.pack(g)).tolist() == g.tolist() and len(N.pack(g)) == 48
    with pytest.raises(ValueError):
        N.unpack("ab")


def _env(threshold=0.25):
    counts = {E.Cell(1.0, False, "other"): (0, 50), E.Cell(1.0, False, "pronk"): (0, 50)}
    draws = ((1.0, N.pack(N.grid(Template.from_rows(TROT, 1.0).pattern))),)
    return E.Envelope(counts, novelty_threshold=threshold, novelty_draws=draws)


def test_a_template_far_from_every_draw_is_declined_and_the_reason_says_how_far():
    env = _env()
    assert env.declines(Template.from_rows(TROT, 1.0)) is None
    assert env.declines(Template.from_rows(PACE, 1.0)) == "1 m/s, no flight, other: 0.500 from every training draw (over 0.250)"
    assert _env(threshold=0.5).declines(Template.from_rows(PACE, 1.0)) is None  # not farther than the threshold
    assert E.Envelope(_env().counts).declines(Template.from_rows(PACE, 1.0)) is None  # no novelty entry: off
    with pytest.raises(ValueError, match="needs the draws"):
        E.Envelope(_env().counts, novelty_threshold=0.25)


def test_reasons_are_counted_by_cell_and_ground_without_their_numbers():
    assert E.kind("1 m/s, no flight, other: 0.281 from every training draw (over 0.083)", "novelty") == \
        "1 m/s, no flight, other: far from every training draw"
    assert E.kind("1 m/s, no flight, other: T 8 outside the draws' 10-30", "length") == \
        "1 m/s, no flight, other: T outside the draws'"
    assert E.kind("1 m/s, flight, pronk", "falls") == "1 m/s, flight, pronk"
    assert E.kind("0 m/s, no flight, 2legs: no training draw", "unseen") == "0 m/s, no flight, 2legs: no training draw"
    assert E.kind("1 m/s, no flight, other: T 8 outside the draws' 10-30", None) == \
        "1 m/s, no flight, other: T 8 outside the draws' 10-30"  # a record without its ground: as it is
    assert _env().declines(Template.from_rows(PACE, 1.0)).ground == "novelty"


def test_the_novelty_entry_round_trips_and_a_malformed_one_is_refused(tmp_path):
    w = tmp_path / "policy.pt"
    w.write_bytes(b"weights")
    env = E.Envelope(_env().counts, weights_sha256=E.sha256(w), novelty_threshold=0.25, novelty_draws=_env().novelty_draws)
    env.write(tmp_path)
    back = E.beside(w)
    assert back == env and back.declines(Template.from_rows(PACE, 1.0)) == env.declines(Template.from_rows(PACE, 1.0))
    body = json.loads((tmp_path / E.FILE).read_text())
    for bad in ({"bins": 32}, {"threshold": 1.5}, {"draws": []}, {"draws": [[0.7, body["novelty"]["draws"][0][1]]]},
                {"draws": [[1.0, "zz"]]}):
        with pytest.raises(E.EnvelopeError, match="malformed"):
            E.from_dict(dict(body, novelty=dict(body["novelty"], **bad)))
