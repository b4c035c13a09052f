import numpy as np

from saytap_eval.language import constants as C


def test_foot_orders_are_the_published_ones():
    assert C.SAYTAP_FOOT_ORDER == ("FL", "FR", "RL", "RR")
    assert C.MENAGERIE_FOOT_ORDER == ("FR", "FL", "RR", "RL")


def test_converters_map_each_foot_to_its_namesake():
    rows = np.array(C.SAYTAP_FOOT_ORDER, dtype=object)
    men = C.saytap_to_menagerie(rows)
    assert tuple(men) == C.MENAGERIE_FOOT_ORDER
    assert tuple(C.menagerie_to_saytap(men)) == C.SAYTAP_FOOT_ORDER


def test_converters_are_inverse_on_arrays():
    x = np.random.default_rng(0).random((4, 7))
    np.testing.assert_array_equal(C.menagerie_to_saytap(C.saytap_to_menagerie(x)), x)


def test_velocity_set_and_rates():
    assert C.VELOCITIES == (-1.0, -0.5, 0.0, 0.5, 1.0)
    assert C.CONTROL_HZ == 50 and C.WINDOW == 5
