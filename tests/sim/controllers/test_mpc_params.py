"""``MPCParams`` overrides by name (the teacher's ``--teacher-set``, ``bench/mpc_params.py``'s settings)."""

import json

import pytest

from saytap_eval.sim.controllers.mpc.params import MPCParams, override, parse_fields


def test_override_sets_fields_and_parts_on_a_copy():
    base = MPCParams()
    got = override(base, {"narrow_long": 0.95, "srb.horizon": 24, "srb.mu": 0.3, "narrow_ramp": [0.2, 0.6]})
    assert (got.narrow_long, got.srb.horizon, got.srb.mu, got.narrow_ramp) == (0.95, 24, 0.3, (0.2, 0.6))
    assert (base.narrow_long, base.srb.horizon, base.srb.mu) == (0.95, 16, None)  # the original is untouched
    assert override(base, [("com_height", 1)]).com_height == 1  # an int where a float is
    q = override(base, {"srb.q": [1.0] * 13})
    assert q.srb.q.shape == (13,) and (q.srb.q == 1.0).all() and (base.srb.q != 1.0).any()
    assert override(base, ()) is not base and override(base, ()).narrow_long == base.narrow_long


@pytest.mark.parametrize("fields, says", [
    ({"nope": 1}, "no field 'nope' (fields: catch_offset"),
    ({"srb.nope": 1}, "no field 'srb.nope'"),
    ({"legs.horizon": 1}, "no field 'legs.horizon'"),
    ({"narrow_long": "x"}, "'narrow_long' takes a float, got 'x'"),
    ({"srb.horizon": 2.5}, "takes a int, got 2.5"),
    ({"model_mass": 1}, "takes a bool, got 1"),
    ({"narrow_long": True}, "takes a float, got True"),
    ({"narrow_ramp": (0.3,)}, "takes a tuple"),
    ({"srb.q": (1.0, 2.0)}, "takes a ndarray"),
])
def test_override_refuses_unknown_fields_and_other_kinds(fields, says):
    with pytest.raises(ValueError, match=says.replace("(", r"\(").replace(".", r"\.")):
        override(MPCParams(), fields)


def test_parse_fields_reads_literals_and_names_a_malformed_item():
    assert parse_fields(["narrow_long=0.95", " srb.mu = None", "hold_position='never'", "narrow_ramp=(0.2, 0.6)"]) == {
        "narrow_long": 0.95, "srb.mu": None, "hold_position": "never", "narrow_ramp": (0.2, 0.6)}
    for bad, says in (("narrow_long", "is not FIELD=VALUE"), ("=1", "is not FIELD=VALUE"),
                      ("narrow_long=wide", "'wide' is not a number")):
        with pytest.raises(ValueError, match=says):
            parse_fields([bad])


def test_a_changed_default_is_always_stated_and_read_back_by_date():
    """``DEFAULTS_BEFORE``: a set of changes names every field whose default changed (at today's value
    when not given); a stored set that lacks one was stored before the change and had the old value."""
    from saytap_eval.sim.controllers.mpc.params import DEFAULTS_BEFORE, as_stored, changes, stating_defaults

    assert dict(DEFAULTS_BEFORE) == {"max_flight": 0, "narrow_long": 0.85}
    assert (MPCParams().max_flight, MPCParams().narrow_long) == (8, 0.95)
    assert stating_defaults((("narrow_long", 0.9),)) == (("narrow_long", 0.9), ("max_flight", 8))
    assert stating_defaults({"max_flight": 0}) == (("max_flight", 0), ("narrow_long", 0.95))
    assert as_stored([["narrow_long", 0.95]]) == [["narrow_long", 0.95], ["max_flight", 0]]
    assert as_stored(None) == [["max_flight", 0], ["narrow_long", 0.85]]
    assert as_stored([["max_flight", 8]]) == [["max_flight", 8], ["narrow_long", 0.85]]
    assert changes(stating_defaults(())) == [] and changes(as_stored([])) == [["max_flight", 0], ["narrow_long", 0.85]]


def test_an_unknown_hold_position_is_refused_however_the_params_are_made():
    """Any word but the three would act as "always"; built directly or through ``override``, it is refused."""
    with pytest.raises(ValueError, match="'hold_position' is one of always, never, standing, got 'stand'"):
        MPCParams(hold_position="stand")
    with pytest.raises(ValueError, match="got 'stand'"):
        override(MPCParams(), {"hold_position": "stand"})
    assert MPCParams(hold_position="standing").hold_position == "standing"


def test_settings_name_every_field_and_build_the_same_controller_again():
    from saytap_eval.sim.controllers.mpc.params import settings, settings_id

    p = override(MPCParams(), {"max_flight": 0, "srb.mu": 0.3, "swing.raised": (0.0, 0.0, -0.1)})
    values = settings(p)
    assert json.loads(json.dumps(values)) == values  # JSON as it is (arrays and tuples as lists)
    assert values["max_flight"] == 0 and values["srb.mu"] == 0.3 and values["swing.raised"] == [0.0, 0.0, -0.1]
    assert settings(override(MPCParams(), values)) == values  # the names override takes
    assert settings_id(values) == settings_id(dict(reversed(values.items())))  # order does not count
    assert settings_id(values) != settings_id(settings(MPCParams())) and len(settings_id(values)) == 12
