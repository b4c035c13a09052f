"""The shipped controllers walk (issue 9): a trot at 0.5 m/s is realized, not just stood through.

Every shipped controller is checked: each folder of ``policy/`` with a ``policy.pt``
(the paper controller, v2, v3, v4, the distilled student), and ``policy/default.toml`` names one of them.
"""

import pytest

pytest.importorskip("mujoco")
pytest.importorskip("torch")

from saytap_eval.paths import policy_dir  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402
from saytap_eval.sim.rollout import simulate  # noqa: E402

SHIPPED = sorted(p.relative_to(policy_dir()).as_posix() for p in policy_dir().glob("*/policy.pt"))


def test_the_default_and_the_paper_controller_are_shipped():
    from saytap_eval.sim.controllers.default import default_policy_path
    from saytap_eval.sim.controllers.names import get_controller, names

    assert "paper/policy.pt" in SHIPPED and default_policy_path().relative_to(policy_dir()).as_posix() in SHIPPED
    assert {"default", "paper", "v4"} <= set(names())
    assert get_controller("default").path == default_policy_path()  # a name, not a copy of the weights
    assert not (policy_dir() / "policy.pt").exists()


@pytest.mark.parametrize("weights", SHIPPED)
def test_shipped_policy_trots_forward_at_half_a_metre_per_second(weights):
    trot = build("TROT", 26, 0.5, 0.5)
    (res,) = simulate([trot], MLPPolicy(policy_dir() / weights), seconds=5.0, seed=0)
    assert not res.fell
    assert res.contact_agreement >= 0.85, res.as_dict()
    assert abs(res.mean_vx - 0.5) <= 0.15, res.as_dict()
    assert res.swing_recall >= 0.7, res.as_dict()  # the feet really lift: all-down would score 0
