"""The double-pass policy is mirror-equivariant; the shipped controller loads and keeps the robot up."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from saytap_eval.paths import policy_dir  # noqa: E402
from saytap_eval.sim.mirror import mirror_act, mirror_obs  # noqa: E402
from saytap_eval.sim.policy import build_mlp, double_pass  # noqa: E402


def test_double_pass_is_mirror_equivariant():
    torch.manual_seed(0)
    mlp = build_mlp()
    s = np.random.default_rng(0).normal(size=(5, 65)).astype(np.float32)
    with torch.no_grad():
        a = double_pass(mlp, torch.from_numpy(s)).numpy()
        b = double_pass(mlp, torch.from_numpy(mirror_obs(s).astype(np.float32))).numpy()
    np.testing.assert_allclose(b, mirror_act(a), atol=1e-5)


@pytest.mark.skipif(not (policy_dir() / "policy.pt").exists(), reason="no shipped controller in policy/")
def test_shipped_policy_keeps_the_robot_upright_trotting():
    pytest.importorskip("mujoco")
    from saytap_eval.interfaces.ours import EXAMPLES
    from saytap_eval.sim.evaluate import simulate
    from saytap_eval.sim.policy import MLPPolicy
    from saytap_eval.template import Template

    ex = EXAMPLES[0]
    t = Template.from_rows([ex["rows"][f] for f in ("FL", "FR", "RL", "RR")], ex["velocity"])
    res = simulate([t, Template(np.ones((4, 26)), 0.0)], MLPPolicy(), seconds=3.0)
    assert [r.status for r in res] == ["ok", "ok"]
    assert res[1].contact_agreement > 0.8


def test_rollouts_are_deterministic_for_a_seed():
    pytest.importorskip("mujoco")
    from saytap_eval.sim.evaluate import simulate
    from saytap_eval.sim.policy import ZeroPolicy
    from saytap_eval.template import Template

    t = Template.from_rows(["1100"] * 4, 0.5)
    a = simulate([t], ZeroPolicy(), seconds=1.0, seed=4)[0]
    b = simulate([t], ZeroPolicy(), seconds=1.0, seed=4)[0]
    np.testing.assert_array_equal(a.vx, b.vx)
    assert a.as_dict() == b.as_dict()


def test_a_templates_rollout_does_not_depend_on_its_batch():
    pytest.importorskip("mujoco")
    from saytap_eval.generator import generate_seeded
    from saytap_eval.sim.evaluate import simulate
    from saytap_eval.sim.policy import ZeroPolicy

    t = generate_seeded("TROT", 3, 0.5)
    alone = simulate([t], ZeroPolicy(), seconds=1.0)[0]
    shared = simulate([generate_seeded("PACE", 1, 1.0), t], ZeroPolicy(), seconds=1.0)[1]
    np.testing.assert_allclose(alone.vx, shared.vx, atol=1e-9)
