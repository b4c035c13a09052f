"""The shipped controllers walk (issue 9): a trot at 0.5 m/s is realized, not just stood through.

Every shipped controller is checked: the default (``policy/policy.pt``) and each one kept beside it
for comparison (``policy/<name>/policy.pt``: the paper controller, v2, v3, v4).
"""

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("torch")

from saytap_eval.paths import policy_dir  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402
from saytap_eval.sim.rollout import simulate  # noqa: E402

SHIPPED = ["policy.pt"] + sorted(p.relative_to(policy_dir()).as_posix() for p in policy_dir().glob("*/policy.pt"))


def test_the_default_and_the_paper_controller_are_shipped():
    assert SHIPPED[0] == "policy.pt" and "paper/policy.pt" in SHIPPED


@pytest.mark.parametrize("weights", SHIPPED)
def test_shipped_policy_trots_forward_at_half_a_metre_per_second(weights):
    trot = build("TROT", 26, 0.5, 0.5)
    (res,) = simulate([trot], MLPPolicy(policy_dir() / weights), seconds=5.0, seed=0)
    assert not res.fell
    assert res.contact_agreement >= 0.85, res.as_dict()
    assert abs(res.mean_vx - 0.5) <= 0.15, res.as_dict()
    assert res.swing_recall >= 0.7, res.as_dict()  # the feet really lift: all-down would score 0
