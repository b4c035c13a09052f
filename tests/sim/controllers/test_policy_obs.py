"""A controller's observation options travel with its weights: evaluation observes as it was trained."""

from dataclasses import asdict

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("mujoco")

from saytap_eval.paths import policy_dir  # noqa: E402
from saytap_eval.sim.config import SimConfig  # noqa: E402
from saytap_eval.sim.controllers.base import ZeroPolicy  # noqa: E402
from saytap_eval.sim.controllers.policy import MLPPolicy, PolicyLoadError, build_mlp  # noqa: E402
from saytap_eval.sim.obs import PAPER, ObsOptions  # noqa: E402
from saytap_eval.sim.patterns import build  # noqa: E402
from saytap_eval.sim.rollout import policy_eval_config, simulate  # noqa: E402


def save(path, in_dim: int, config: dict | None) -> str:
    torch.manual_seed(0)
    mlp = build_mlp(in_dim, hidden=(16,))
    for p in mlp.parameters():
        p.data.mul_(0.01)  # near-zero actions: the robot holds its pose
    meta = {"iterations": 0} if config is None else {"iterations": 0, "config": config}
    torch.save({"mlp": mlp.state_dict(), "hidden": [16], "meta": meta}, path)
    return str(path)


class Recording(MLPPolicy):
    """The policy, noting the width of every observation it is given."""

    widths: list

    def act(self, obs):
        self.widths.append(obs.shape[1])
        return super().act(obs)


def test_a_look_ahead_8_policy_is_evaluated_with_an_8_step_window(tmp_path):
    path = save(tmp_path / "p.pt", 77, asdict(SimConfig(look_ahead=8)))
    policy = Recording(path)
    policy.widths = []
    assert policy.obs == ObsOptions(8, False) and policy.describe()["obs"] == {"look_ahead": 8, "phase_input": False}
    cfg = policy_eval_config(policy, 3, seed=1)
    assert cfg.look_ahead == 8 and not cfg.phase_input and cfg.noise_level == 0 and not cfg.randomize
    simulate([build("TROT", 20, 0.5, 0.5)], policy, seconds=0.2)
    assert set(policy.widths) == {77}  # every step (near-zero actions: the robot may sink, that is no matter)


def test_phase_input_travels_too(tmp_path):
    path = save(tmp_path / "p.pt", 67, {"look_ahead": 5, "phase_input": True})
    policy = Recording(path)
    policy.widths = []
    simulate([build("STAND_STILL", 20, 1.0)], policy, seconds=0.1)
    assert set(policy.widths) == {67}


def test_a_policy_without_the_fields_means_the_papers_observation(tmp_path):
    old_config = {"num_envs": 512, "seed": 0, "distribution": "wide"}  # as controllers trained before the options
    for config in (None, old_config):
        p = MLPPolicy(save(tmp_path / "p.pt", 65, config))
        assert p.obs == PAPER and "obs" not in p.describe()
    assert policy_eval_config(ZeroPolicy(), 2).obs == PAPER


def test_a_privileged_critic_leaves_the_policy_and_its_evaluation_as_they_were(tmp_path):
    p = MLPPolicy(save(tmp_path / "p.pt", 65, asdict(SimConfig(privileged_critic=True))))
    assert p.obs == PAPER and "obs" not in p.describe() and not policy_eval_config(p, 2).privileged_critic


@pytest.mark.skipif(not (policy_dir() / "default.toml").exists(), reason="no shipped controllers in policy/")
@pytest.mark.parametrize("name", ["v4/policy.pt", "paper/policy.pt", "v2/policy.pt"])
def test_the_shipped_controllers_state_the_papers_observation(name):
    p = MLPPolicy(policy_dir() / name)
    assert p.obs == PAPER and p.mlp[0].in_features == 65


@pytest.mark.parametrize("width,config,match", [
    (65, {"look_ahead": 8}, "first layer takes 65 inputs.*look-ahead 8 steps.*give 77"),
    (77, None, "first layer takes 77 inputs.*give 65"),
    (67, {"phase_input": False}, "takes 67 inputs"),
    (65, {"look_ahead": 0}, "bad observation options"),
    (65, {"phase_input": "yes"}, "bad observation options"),
    (65, "not a dict", "bad observation options"),
])
def test_a_width_that_contradicts_the_stated_options_is_refused(tmp_path, width, config, match):
    path = tmp_path / "p.pt"
    torch.save({"mlp": build_mlp(width, hidden=(16,)).state_dict(), "hidden": [16],
                "meta": {"config": config} if config is not None else {}}, path)
    with pytest.raises(PolicyLoadError, match=match):
        MLPPolicy(path)


def test_simulate_cli_runs_a_look_ahead_policy_and_refuses_a_contradicting_one(tmp_path, capsys):
    from saytap_eval.cli.main import main

    tpl = tmp_path / "t.txt"
    tpl.write_text("\n".join(["1" * 20] * 4))
    good = save(tmp_path / "good.pt", 77, {"look_ahead": 8})
    assert main(["simulate", "--template", str(tpl), "--seconds", "0.2", "--policy", good]) in (0, 1)
    bad = save(tmp_path / "bad.pt", 77, {"look_ahead": 5})
    assert main(["simulate", "--template", str(tpl), "--seconds", "0.2", "--policy", bad]) == 2
    err = capsys.readouterr().err
    assert "first layer takes 77 inputs" in err and "Traceback" not in err


def test_the_double_pass_of_a_wider_policy_is_mirror_equivariant():
    from saytap_eval.sim.controllers.policy import double_pass
    from saytap_eval.sim.mirror import mirror_act, mirror_obs

    opts = ObsOptions(9, True)
    mlp = build_mlp(opts.dim, hidden=(32,))
    s = np.random.default_rng(0).normal(size=(4, opts.dim)).astype(np.float32)
    with torch.no_grad():
        a = double_pass(mlp, torch.from_numpy(s)).numpy()
        b = double_pass(mlp, torch.from_numpy(mirror_obs(s).astype(np.float32))).numpy()
    np.testing.assert_allclose(b, mirror_act(a), atol=1e-5)


def test_a_history_policy_states_it_and_is_evaluated_with_it(tmp_path):
    opts = ObsOptions(16, True, False, 2)
    path = save(tmp_path / "h.pt", opts.dim, {"look_ahead": 16, "phase_input": True, "obs_history": 2})
    policy = Recording(path)
    policy.widths = []
    assert policy.obs == opts and policy.describe()["obs"]["obs_history"] == 2
    simulate([build("TROT", 20, 0.5, 0.5)], policy, seconds=0.1)
    assert set(policy.widths) == {opts.dim}


def test_the_double_pass_with_a_history_is_mirror_equivariant_and_checks_the_width():
    from saytap_eval.sim.controllers.policy import double_pass
    from saytap_eval.sim.mirror import mirror_act, mirror_obs

    opts = ObsOptions(16, True, False, 3)
    mlp = build_mlp(opts.dim, hidden=(32,))
    s = np.random.default_rng(0).normal(size=(4, opts.dim)).astype(np.float32)
    with torch.no_grad():
        a = double_pass(mlp, torch.from_numpy(s), opts).numpy()
        b = double_pass(mlp, torch.from_numpy(mirror_obs(s, opts).astype(np.float32)), opts).numpy()
        np.testing.assert_allclose(b, mirror_act(a), atol=1e-5)
        with pytest.raises(ValueError, match="237 wide"):
            double_pass(mlp, torch.from_numpy(s), ObsOptions(16, True))
