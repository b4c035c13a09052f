"""PPO fine-tune with a cloning term (issue 20): the student starts as the actor, warm-up leaves it
alone, the cloning gradient joins PPO's, and the run folder is a train run folder. Tiny runs: the
machinery, not the result (bench/RESULTS.md measures that)."""

import json
from dataclasses import asdict, replace

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("mujoco")
pytest.importorskip("rsl_rl")

from saytap_eval.errors import UsageError  # noqa: E402
from saytap_eval.sim.config import sim_config_from  # noqa: E402
from saytap_eval.sim.controllers.policy import HIDDEN, MLPPolicy  # noqa: E402
from saytap_eval.sim.train import finetune as F  # noqa: E402


def _student(folder, trainer="distill (behaviour cloning + DAgger from the mpc reference)", history: int = 0):
    """A student file as distill writes one (random weights, the student's observation)."""
    import torch

    from saytap_eval.sim.controllers.policy import build_mlp
    from saytap_eval.sim.train.distill import default_config

    sim = replace(default_config().sim, obs_history=history)
    folder.mkdir(parents=True, exist_ok=True)
    mlp = build_mlp(in_dim=sim.obs.dim)
    torch.save({"mlp": mlp.state_dict(), "hidden": list(HIDDEN), "meta": {"trainer": trainer, "config": asdict(sim)}},
               folder / "policy.pt")
    rng = np.random.default_rng(0)
    labels = rng.normal(size=(64, sim.obs.dim)).astype(np.float32), rng.normal(size=(64, 12)).astype(np.float32)
    return mlp, labels


TINY = F.FinetuneConfig(iterations=2, num_envs=4, critic_warmup=1, cloning_batch=16)


def test_the_student_starts_as_the_actor_and_warm_up_leaves_it_alone(tmp_path):
    import torch

    mlp, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    after = torch.load(tmp_path / "w" / "policy.pt", weights_only=True)["mlp"]
    for k, v in mlp.state_dict().items():
        assert torch.equal(after[k], v), k  # one iteration of warm-up: only the critic moved
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["init_from"]["student"] == str(tmp_path / "s") and meta["init_from"]["labels"] == 64
    assert meta["ppo"]["init_std"] == 0.3 and meta["config"]["look_ahead"] == 16
    assert meta["config"]["rewards"]["termination"] == 0.0


def test_a_fall_penalty_reaches_the_environment_and_the_record(tmp_path):
    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, termination=-100.0), torch_threads=1,
               say=lambda m: None, labels=labels)
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["config"]["rewards"]["termination"] == -100.0
    assert meta["init_from"]["finetune"]["termination"] == -100.0
    with pytest.raises(ValueError, match="fall penalty"):
        replace(TINY, termination=1.0)


def test_a_higher_fall_height_reaches_the_environment_and_the_record_and_the_default_keeps_the_students(tmp_path):
    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, min_height=0.27), torch_threads=1,
               say=lambda m: None, labels=labels)
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["config"]["min_height"] == 0.27 and meta["init_from"]["finetune"]["min_height"] == 0.27
    F.finetune(tmp_path / "d", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    assert json.loads((tmp_path / "d" / "meta.json").read_text())["config"]["min_height"] == 0.25
    for bad in (0.1, 0.4):
        with pytest.raises(ValueError, match="min_height is a trunk height"):
            replace(TINY, min_height=bad)


def test_a_low_trunk_penalty_reaches_the_environment_and_the_record(tmp_path):
    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, low_height=-100.0, height_floor=0.27),
               torch_threads=1, say=lambda m: None, labels=labels)
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["config"]["rewards"]["low_height"] == -100.0 and meta["config"]["height_floor"] == 0.27
    assert meta["init_from"]["finetune"]["low_height"] == -100.0
    assert sim_config_from(meta["config"]).rewards.low_height == -100.0  # the card reads it back
    with pytest.raises(ValueError, match="low_height is a penalty"):
        replace(TINY, low_height=5.0)
    with pytest.raises(ValueError, match="height_floor is a trunk height"):
        replace(TINY, height_floor=0.5)


def test_a_friction_power_reaches_the_environment_and_the_default_keeps_the_students(tmp_path):
    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, friction_power=2.0), torch_threads=1,
               say=lambda m: None, labels=labels)
    assert json.loads((tmp_path / "w" / "meta.json").read_text())["config"]["randomization"]["friction_power"] == 2.0
    F.finetune(tmp_path / "d", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    assert json.loads((tmp_path / "d" / "meta.json").read_text())["config"]["randomization"]["friction_power"] == 1.0
    with pytest.raises(ValueError, match="friction_power must be positive"):
        replace(TINY, friction_power=0.0)


def test_a_family_boost_replaces_the_students_and_the_default_keeps_it(tmp_path):
    _, labels = _student(tmp_path / "s")  # its own: none (distill's default)
    boost = (("BOUND", 3.0), ("TROT", 2.0))
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, family_boost=boost), torch_threads=1,
               say=lambda m: None, labels=labels)
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert [tuple(p) for p in meta["config"]["family_boost"]] == list(boost)
    F.finetune(tmp_path / "d", tmp_path / "w", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)  # a fine-tune of the boosted fine-tune keeps its boost
    assert [tuple(p) for p in json.loads((tmp_path / "d" / "meta.json").read_text())["config"]["family_boost"]] == list(boost)
    with pytest.raises(UsageError, match="no family 'GALLOP' in the wide distribution"):
        F.finetune(tmp_path / "x", tmp_path / "s", replace(TINY, family_boost=(("GALLOP", 2.0),)), torch_threads=1,
                   say=lambda m: None, labels=labels)
    assert not (tmp_path / "x").exists()


def test_a_privileged_critic_widens_the_critic_only_and_the_default_keeps_the_students(tmp_path):
    import torch

    from saytap_eval.sim.obs import CRITIC_EXTRA, PRIVILEGED

    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, privileged_critic=True), torch_threads=1,
               say=lambda m: None, labels=labels)
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["config"]["privileged_critic"] is True and meta["init_from"]["finetune"]["privileged_critic"] is True
    sim = sim_config_from(meta["config"])
    state = torch.load(tmp_path / "w" / "checkpoint.pt", weights_only=False)
    widths = {k: state[f"{k}_state_dict"]["mlp.0.weight"].shape[1] for k in ("actor", "critic")}
    assert widths == {"actor": labels[0].shape[1], "critic": labels[0].shape[1] + CRITIC_EXTRA + len(PRIVILEGED)}
    assert sim.obs.dim == labels[0].shape[1]  # the actor sees what the student saw
    F.finetune(tmp_path / "d", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    assert json.loads((tmp_path / "d" / "meta.json").read_text())["config"]["privileged_critic"] is False


def test_after_warm_up_the_actor_moves_and_the_cloning_term_is_measured(tmp_path, monkeypatch):
    import torch

    mlp, labels = _student(tmp_path / "s")
    seen = []
    real = F.CloningTerm.attach

    def spy(self, alg):
        seen.append(self)
        real(self, alg)

    monkeypatch.setattr(F.CloningTerm, "attach", spy)
    F.finetune(tmp_path / "w", tmp_path / "s", TINY, torch_threads=1, say=lambda m: None, labels=labels)
    after = MLPPolicy(tmp_path / "w" / "policy.pt")
    assert after.obs.look_ahead == 16 and after.act(labels[0][:2]).shape == (2, 12)
    moved = torch.load(tmp_path / "w" / "policy.pt", weights_only=True)["mlp"]
    assert any(not torch.equal(moved[k], v) for k, v in mlp.state_dict().items())
    assert seen[0].iteration == 2 and np.isfinite(seen[0].last_loss)


def test_a_student_with_a_history_fine_tunes_with_it(tmp_path):
    """The actor's double pass mirrors the history frames (ppo.train tells it the options)."""
    _, labels = _student(tmp_path / "s", history=2)
    F.finetune(tmp_path / "w", tmp_path / "s", TINY, torch_threads=1, say=lambda m: None, labels=labels)
    after = MLPPolicy(tmp_path / "w" / "policy.pt")
    assert after.obs.obs_history == 2 and after.act(labels[0][:2]).shape == (2, 12)


def test_a_student_that_is_not_distilled_or_has_no_labels_is_refused(tmp_path):
    _student(tmp_path / "ppo", trainer="")
    with pytest.raises(UsageError, match="not a distilled student"):
        F.finetune(tmp_path / "w", tmp_path / "ppo", TINY, say=lambda m: None)
    _student(tmp_path / "s")
    with pytest.raises(UsageError, match="no data/round"):
        F.finetune(tmp_path / "w", tmp_path / "s", TINY, say=lambda m: None)
    with pytest.raises(ValueError, match="positive"):
        F.FinetuneConfig(init_std=0)


def test_a_fine_tuned_student_fine_tunes_again_on_another_runs_labels(tmp_path):
    """PPO + DAgger alternation: the fine-tune's folder has no labels, ``labels_from`` gives them."""
    _, labels = _student(tmp_path / "s")
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    with pytest.raises(UsageError, match="--labels-from"):
        F.finetune(tmp_path / "w2", tmp_path / "w", TINY, say=lambda m: None)
    (tmp_path / "redo" / "data").mkdir(parents=True)
    np.savez(tmp_path / "redo" / "data" / "round_0.npz", obs=labels[0][:40], act=labels[1][:40])
    F.finetune(tmp_path / "w2", tmp_path / "w", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels_from=tmp_path / "redo")
    start = json.loads((tmp_path / "w2" / "meta.json").read_text())["init_from"]
    assert start["student"] == str(tmp_path / "w") and start["labels"] == 40
    assert start["labels_from"] == str(tmp_path / "redo")
    np.savez(tmp_path / "redo" / "data" / "round_0.npz", obs=labels[0][:40, :9], act=labels[1][:40])
    with pytest.raises(UsageError, match="9 inputs"):
        F.finetune(tmp_path / "w3", tmp_path / "w", TINY, say=lambda m: None, labels_from=tmp_path / "redo")


def test_sim_config_round_trips_through_meta_and_refuses_unknown_fields():
    from saytap_eval.sim.train.distill import default_config

    sim = default_config().sim
    assert sim_config_from(json.loads(json.dumps(asdict(sim)))) == sim
    assert sim_config_from({"look_ahead": 8}).look_ahead == 8
    with pytest.raises(ValueError, match="unknown SimConfig field"):
        sim_config_from({"warp": 9})


def test_hard_draws_screen_the_starting_student_once_and_reach_the_environment(tmp_path, monkeypatch):
    """``mine_share``: the starting student is screened (``mining.screen``, faked here: a pool), the
    fine-tune's environment gets the pool (``A1Env.mix_in``) and the record its sizes; off by default."""
    from saytap_eval.sim import env as env_mod
    from saytap_eval.sim import patterns
    from saytap_eval.sim.train import mining

    _, labels = _student(tmp_path / "s")
    hard = patterns.build("BOUND", 24, 0.35, 1.0, rear_shift=0.2)
    screened, mixed = [], []
    monkeypatch.setattr(mining, "screen", lambda path, sim, n, seed, pool: screened.append((path, n, seed, pool))
                        or {"BOUND": [hard] * 5})
    real_mix = env_mod.A1Env.mix_in
    monkeypatch.setattr(env_mod.A1Env, "mix_in", lambda self, pool, share: mixed.append(share) or real_mix(self, pool, share))
    F.finetune(tmp_path / "w", tmp_path / "s", replace(TINY, iterations=1, mine_share=0.4, mine_draws=9, seed=3),
               torch_threads=1, say=lambda m: None, labels=labels)
    assert screened == [(tmp_path / "s" / "policy.pt", 9, 3, "training")] and mixed == [0.4]
    meta = json.loads((tmp_path / "w" / "meta.json").read_text())
    assert meta["init_from"]["mined"] == {"BOUND": 5} and meta["init_from"]["finetune"]["mine_share"] == 0.4
    F.finetune(tmp_path / "d", tmp_path / "s", replace(TINY, iterations=1), torch_threads=1, say=lambda m: None,
               labels=labels)
    assert len(screened) == 1 and mixed == [0.4]
    assert "mined" not in json.loads((tmp_path / "d" / "meta.json").read_text())["init_from"]
    with pytest.raises(ValueError, match="mine_share must be a share"):
        replace(TINY, mine_share=-0.1)
    with pytest.raises(ValueError, match="mine_pool must be one of training, stress"):
        replace(TINY, mine_pool="replay")
