"""The shipped controller walks (issue 9): a trot at 0.5 m/s is realized, not just stood through."""

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("torch")

from saytap_eval.sim.evaluate import simulate  # noqa: E402
from saytap_eval.sim.policy import MLPPolicy  # noqa: E402
from saytap_eval.sim.wide import build  # noqa: E402


def test_shipped_policy_trots_forward_at_half_a_metre_per_second():
    trot = build("TROT", 26, 0.5, 0.5)
    (res,) = simulate([trot], MLPPolicy(), seconds=5.0, seed=0)
    assert not res.fell
    assert res.contact_agreement >= 0.85, res.as_dict()
    assert abs(res.mean_vx - 0.5) <= 0.15, res.as_dict()
    assert res.swing_recall >= 0.7, res.as_dict()  # the feet really lift: all-down would score 0
