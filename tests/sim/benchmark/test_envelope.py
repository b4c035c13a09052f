"""The envelope's writer: counts per cell, the check on new draws, its command line and its card section,
on hand-made templates and falls (the real walk is ``python -m saytap_eval.sim.benchmark.envelope``)."""

import numpy as np
import pandas as pd
import pytest

from saytap_eval.language.template import Template
from saytap_eval.sim.benchmark import envelope as B
from saytap_eval.sim.controllers import envelope as E

PRONK, TROT = ["1100"] * 4, ["1001", "0110", "0110", "1001"]


def _temps():
    return [Template.from_rows(PRONK, 1.0), Template.from_rows(PRONK, -1.0), Template.from_rows(TROT, 1.0),
            Template.from_rows(TROT, 0.5)]


def test_cell_falls_and_the_check():
    temps = _temps()
    counts = B.cell_falls(temps, [True, True, False, True])
    assert counts == {E.Cell(0.5, False, "other"): (1, 1), E.Cell(1.0, False, "other"): (0, 1),
                      E.Cell(1.0, True, "pronk"): (2, 2)}
    plain = {"status": np.array(["fell", "ok", "fell", "fell"], dtype=object)}
    enveloped = {"status": np.array(["ok", "fell", "fell", "ok"], dtype=object),
                 "declined": np.array(["1 m/s, flight, pronk", "1 m/s, flight, pronk", "", ""], dtype=object)}
    got = B.check(plain, enveloped)
    assert got == {"draws": 4, "falls": 3, "declined": 2, "falls_with_envelope": 2, "declined_fell": 1}


def test_fall_sources_say_which_gait_and_direction_fell_in_each_cell():
    temps = _temps()  # a forward and a backward pronk (one cell), two trots in two cells
    got = B.fall_sources(temps, ["PRONK", "PRONK", "TROT", "TROT"], [True, True, False, True])
    assert got == {"0.5 m/s, no flight, other": {"TROT at 0.5 m/s": 1},
                   "1 m/s, flight, pronk": {"PRONK at -1 m/s": 1, "PRONK at 1 m/s": 1}}
    walk = Template.from_rows(["1110", "1101", "1011", "0111"], -1.0)
    got = B.fall_sources([walk, walk, temps[2]], ["WALK", "WALK", "TROT"], [True, True, True])
    assert got["1 m/s, no flight, other"] == {"WALK at -1 m/s": 2, "TROT at 1 m/s": 1}  # most first
    assert B.fall_sources(temps, ["PRONK"] * 4, [False] * 4) == {}


def test_training_draws_are_every_moving_family_from_one_seed():
    a, b = B.training_draws(3, 11), B.training_draws(3, 11)
    assert len(a) == 3 * 8 and [t.rows() for t in a] == [t.rows() for t in b]
    families = B.training_families(3)
    assert len(families) == len(a) and families[:3] == [families[0]] * 3 and "STAND_STILL" not in families
    assert [t.rows() for t in B.training_draws(3, 12)] != [t.rows() for t in a]


def test_the_command_names_only_options_off_their_defaults():
    cfg = B.default_config()
    assert B.command("policy/x", cfg) == "python -m saytap_eval.sim.benchmark.envelope policy/x"
    from dataclasses import replace

    assert B.command("p", replace(cfg, draws=40, fall_bound=0.05)).endswith("p --draws 40 --fall-bound 0.05")
    assert B.command("p", replace(cfg, novelty_quantile=0.99)).endswith("p --novelty-quantile 0.99")


def test_the_card_section_lists_declined_cells_the_check_and_declines_per_preset():
    env = E.Envelope({E.Cell(1.0, True, "pronk"): (11, 24), E.Cell(0.5, False, "other"): (0, 50)},
                     source={"command": "python -m saytap_eval.sim.benchmark.envelope policy/x", "draws_per_family": 120},
                     check={"draw_seed": 12, "draws": 960, "falls": 70, "declined": 24, "falls_with_envelope": 60})
    frames = {("wide", "nominal"): pd.DataFrame({"declined": ["1 m/s, flight, pronk", None, ""]}),
              ("wide", "push"): pd.DataFrame({"declined": [float("nan")] * 2})}
    text = B.section(env, frames)
    assert "| 1 m/s, flight, pronk | 11 / 24 |" in text and "0.5 m/s, no flight" not in text
    assert "falls on 70 without the envelope and 60 with it, declining 24" in text
    assert "| wide | nominal | 3 | 1 |" in text and "| wide | push | 2 | 0 |" in text
    assert "farther than" not in text  # no novelty entry
    from dataclasses import replace

    far = replace(env, novelty_threshold=0.083, novelty_draws=((1.0, "0" * 48),),
                  source={**env.source, "config": {"novelty_quantile": 0.99}})
    assert "one farther than 0.083 from every draw of its speed band (the 0.99 quantile" in B.section(far, frames)


@pytest.mark.parametrize("argv, word", [(["nowhere"], "no policy.pt"),
                                        (["{d}", "--draw-seed", "3", "--check-seed", "3"], "seeds differ"),
                                        (["{d}", "--novelty-quantile", "1.5"], "--novelty-quantile")])
def test_bad_arguments_exit_2(tmp_path, capsys, argv, word):
    (tmp_path / "policy.pt").write_bytes(b"x")
    with pytest.raises(SystemExit) as exc:
        B.main([a.format(d=tmp_path) for a in argv])
    assert exc.value.code == 2 and word in capsys.readouterr().err
