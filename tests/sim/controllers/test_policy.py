"""The double-pass policy is mirror-equivariant; the shipped controller loads and keeps the robot up."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from saytap_eval.paths import policy_dir  # noqa: E402
from saytap_eval.sim.controllers.policy import build_mlp, double_pass  # noqa: E402
from saytap_eval.sim.mirror import mirror_act, mirror_obs  # noqa: E402


def test_double_pass_is_mirror_equivariant():
    torch.manual_seed(0)
    mlp = build_mlp()
    s = np.random.default_rng(0).normal(size=(5, 65)).astype(np.float32)
    with torch.no_grad():
        a = double_pass(mlp, torch.from_numpy(s)).numpy()
        b = double_pass(mlp, torch.from_numpy(mirror_obs(s).astype(np.float32))).numpy()
    np.testing.assert_allclose(b, mirror_act(a), atol=1e-5)


@pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller in policy/")
def test_shipped_policy_keeps_the_robot_upright_trotting():
    pytest.importorskip("mujoco")
    from saytap_eval.language.interfaces.ours import EXAMPLES
    from saytap_eval.language.template import Template
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import simulate

    ex = EXAMPLES[0]
    t = Template.from_rows([ex["rows"][f] for f in ("FL", "FR", "RL", "RR")], ex["velocity"])
    res = simulate([t, Template(np.ones((4, 26)), 0.0)], MLPPolicy(), seconds=3.0)
    assert [r.status for r in res] == ["ok", "ok"]
    assert res[1].contact_agreement > 0.8


def test_rollouts_are_deterministic_for_a_seed():
    pytest.importorskip("mujoco")
    from saytap_eval.language.template import Template
    from saytap_eval.sim.controllers.base import ZeroPolicy
    from saytap_eval.sim.rollout import simulate

    t = Template.from_rows(["1100"] * 4, 0.5)
    a = simulate([t], ZeroPolicy(), seconds=1.0, seed=4)[0]
    b = simulate([t], ZeroPolicy(), seconds=1.0, seed=4)[0]
    np.testing.assert_array_equal(a.vx, b.vx)
    assert a.as_dict() == b.as_dict()


def test_a_templates_rollout_does_not_depend_on_its_batch():
    pytest.importorskip("mujoco")
    from saytap_eval.language.generator import generate_seeded
    from saytap_eval.sim.controllers.base import ZeroPolicy
    from saytap_eval.sim.rollout import simulate

    t = generate_seeded("TROT", 3, 0.5)
    alone = simulate([t], ZeroPolicy(), seconds=1.0)[0]
    shared = simulate([generate_seeded("PACE", 1, 1.0), t], ZeroPolicy(), seconds=1.0)[1]
    np.testing.assert_allclose(alone.vx, shared.vx, atol=1e-9)


class _Collapse:
    """Folds every leg (large thigh and calf targets): the trunk drops below 0.25 m within a few steps."""

    name = "collapse"

    def act(self, obs):
        a = np.zeros((len(obs), 12), dtype=np.float32)
        a[:, 1::3] = 4.0
        a[:, 2::3] = 4.0
        return a


def test_a_fall_counts_every_later_step_as_a_mismatch():
    pytest.importorskip("mujoco")
    from saytap_eval.language.template import Template
    from saytap_eval.sim.rollout import simulate

    t = Template.from_rows(["1100"] * 4, 0.0)
    r = simulate([t], _Collapse(), seconds=2.0)[0]
    assert r.fell and 0 < r.steps < 100 and r.horizon_steps == 100
    assert r.fall_time_s == pytest.approx(r.steps * 0.02)
    matches = int((r.desired == r.realized).sum())  # the measured steps only
    assert r.contact_agreement == pytest.approx(matches / (4 * 100), abs=1e-4)
    assert r.contact_agreement <= r.steps / 100
    assert r.mean_vx is None and r.heading_drift_deg is None  # fell before the first second was over


def test_batched_and_single_runs_give_identical_numbers():
    pytest.importorskip("mujoco")
    from saytap_eval.language.generator import generate_seeded
    from saytap_eval.sim.controllers.base import ZeroPolicy
    from saytap_eval.sim.rollout import simulate

    t = generate_seeded("BOUND", 2, 0.5)
    others = [generate_seeded("PACE", 1, 1.0), generate_seeded("TROT", 5, -0.5)]
    alone = simulate([t], ZeroPolicy(), seconds=1.5, seed=3)[0]
    batch = simulate([others[0], t, others[1]], ZeroPolicy(), seconds=1.5, seed=3)[1]
    assert alone.as_dict() == batch.as_dict()
    np.testing.assert_array_equal(alone.pos, batch.pos)


PRESET_FIELDS = {"damped": "dof_damping", "slippery": "geom_friction", "payload": "body_mass"}


@pytest.mark.parametrize("name", sorted(PRESET_FIELDS))
def test_each_model_preset_changes_the_simulated_model(name):
    pytest.importorskip("mujoco")
    from saytap_eval.language.template import Template
    from saytap_eval.sim.config import eval_config
    from saytap_eval.sim.dynamics import get_preset
    from saytap_eval.sim.env import A1Env

    t = [Template.from_rows(["1100"] * 4, 0.0)]
    nominal = A1Env(eval_config(1), fixed_templates=t).models[0]
    varied = A1Env(eval_config(1), fixed_templates=t, dynamics=get_preset(name)).models[0]
    field = PRESET_FIELDS[name]
    assert not np.allclose(getattr(nominal, field), getattr(varied, field)), field
    others = [f for f in PRESET_FIELDS.values() if f != field]
    for f in others:  # and only its own field
        assert np.allclose(getattr(nominal, f), getattr(varied, f)), f


@pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controller in policy/")
@pytest.mark.parametrize("name", ["damped", "slippery", "payload", "push"])
def test_each_preset_changes_the_rollout_and_is_deterministic_per_seed(name):
    pytest.importorskip("mujoco")
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.patterns import build
    from saytap_eval.sim.rollout import simulate

    policy = MLPPolicy()
    ts = [build("TROT", 20, 0.5, 0.5), build("STAND_STILL", 20, 1.0, 0.0)]
    seconds = 3.2 if name == "push" else 1.5  # the first kick comes 2-3 s in
    a = simulate(ts, policy, seconds=seconds, seed=1, dynamics=name)
    b = simulate(ts, policy, seconds=seconds, seed=1, dynamics=name)
    nominal = simulate(ts, policy, seconds=seconds, seed=1)
    assert [r.as_dict() for r in a] == [r.as_dict() for r in b]
    assert all(r.dynamics == name for r in a)
    for x, n in zip(a, nominal):
        assert not np.allclose(x.pos[: min(len(x.pos), len(n.pos))], n.pos[: min(len(x.pos), len(n.pos))], atol=1e-4)
    if name == "push":  # per-robot push streams: a robot's pushes do not depend on its batch
        alone = simulate(ts[1:], policy, seconds=seconds, seed=1, dynamics=name)[0]
        assert alone.as_dict() == a[1].as_dict()


def test_rollout_reports_progress_once_per_simulated_second():
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.patterns import build
    from saytap_eval.sim.rollout import simulate

    calls = []
    simulate([build("STAND_STILL", 20, 1.0)], MLPPolicy(), seconds=2.5, progress=lambda k, h: calls.append((k, h)))
    assert calls == [(50, 125), (100, 125), (125, 125)]


def test_the_controller_listing_line_reads_a_ppo_or_a_distilled_card(tmp_path):
    from saytap_eval.sim.controllers.names import ControllerSpec, _card_line

    ppo, student = tmp_path / "ppo", tmp_path / "student"
    ppo.mkdir()
    student.mkdir()
    (ppo / "CARD.md").write_text("## Training\n- iterations: 400; environment steps: 4,915,200\n")
    (student / "CARD.md").write_text("## Training\n- 6 rounds, 648,666 teacher labels; teacher share per round\n")
    assert _card_line(ppo).startswith("learned (PPO) iterations: 400")
    assert _card_line(student) == "learned (distilled from mpc) 6 rounds, 648,666 teacher labels; card policy/student/CARD.md"
    (student / "CARD.md").write_text("A student distilled from the reference MPC, fine-tuned by PPO with a cloning term.\n"
                                      "## Training\n- iterations: 170; environment steps: 2,088,960\n")
    assert _card_line(student) == ("learned (distilled from mpc, PPO fine-tune) iterations: 170; environment steps: "
                                   "2,088,960; card policy/student/CARD.md")
    from saytap_eval.sim.controllers import envelope as E

    counts = {E.Cell(1.0, True, "pronk"): (12, 24), E.Cell(1.0, False, "3legs"): (25, 56), E.Cell(0.5, False, "other"): (1, 153)}
    E.Envelope(counts).write(student)  # two declined cells (made here, not measured)
    assert _card_line(student).endswith("card policy/student/CARD.md; envelope: stands on 2 cells and on unseen templates")
    from saytap_eval.sim.controllers import novelty as N

    grid = N.pack(N.grid(E.Template.from_rows(["1100"] * 4, 0.5).pattern))  # one draw to measure against
    E.Envelope(counts, novelty_threshold=0.1, novelty_draws=((0.5, grid),)).write(student)
    assert _card_line(student).endswith("; envelope: stands on 2 cells and on unseen or far templates")
    (student / "envelope.json").write_text("{broken")
    assert _card_line(student).endswith("; envelope: stands on ? cells and on unseen templates")
    read = []
    spec = ControllerSpec("x", load=lambda: None, summary=lambda: read.append(1) or "line")
    assert not read and spec.line() == "line" and read == [1]  # a card is read when its line is asked for
    assert ControllerSpec("y", load=lambda: None, summary="fixed").line() == "fixed"
