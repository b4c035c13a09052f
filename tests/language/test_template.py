import numpy as np
import pytest

from saytap_eval.language.template import Template, TemplateError


def test_valid_template_round_trips_rows():
    rows = ["1100", "0011", "0011", "1100"]
    t = Template.from_rows(rows, 0.5)
    assert t.rows() == rows and t.T == 4 and t.velocity == 0.5


@pytest.mark.parametrize("pattern", [
    np.ones((3, 10)), np.ones((5, 10)), np.ones((4, 0)), np.ones((4, 201)), np.full((4, 5), 2), np.ones(10),
])
def test_invalid_shapes_and_values_are_refused(pattern):
    with pytest.raises(TemplateError):
        Template(pattern, 0.0)


def test_ragged_and_nonbinary_rows_are_refused():
    with pytest.raises(TemplateError, match="unequal"):
        Template.from_rows(["11", "1", "11", "11"])
    with pytest.raises(TemplateError, match="only 0 and 1"):
        Template.from_rows(["12", "11", "11", "11"])


def test_window_is_cyclic_and_starts_at_next_step():
    t = Template.from_rows(["100000", "010000", "001000", "000100"])
    w = t.window(4)  # steps 5, 6, 7=1, 8=2, 9=3 (mod 6)
    assert w.shape == (4, 5)
    np.testing.assert_array_equal(w[:, 0], t.pattern[:, 5])
    np.testing.assert_array_equal(w[:, 1], t.pattern[:, 0])
    np.testing.assert_array_equal(w[:, 4], t.pattern[:, 3])


def test_pattern_is_read_only():
    t = Template.from_rows(["1", "1", "1", "1"])
    with pytest.raises(ValueError):
        t.pattern[0, 0] = 0
