"""A checkpoint adapted to other observation options keeps its controller's actions (widen.py)."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from saytap_eval.sim.controllers.policy import build_mlp, double_pass  # noqa: E402
from saytap_eval.sim.obs import PAPER, ObsOptions, column_map  # noqa: E402
from saytap_eval.sim.train.warm_start import adapt_checkpoint, checkpoint_obs  # noqa: E402

HID = (16, 8)


def fake_checkpoint(obs: ObsOptions = PAPER) -> dict:
    """An rsl_rl 5.x checkpoint in miniature: actor (std + MLP), critic, and Adam after one step."""
    torch.manual_seed(0)
    actor, critic = build_mlp(obs.dim, 12, HID), build_mlp(obs.critic_dim, 1, HID)
    actor_sd = {"distribution.std_param": torch.ones(12), **{f"mlp.{k}": v for k, v in actor.state_dict().items()}}
    critic_sd = {f"mlp.{k}": v for k, v in critic.state_dict().items()}
    params = [torch.nn.Parameter(v.clone()) for v in [*actor_sd.values(), *critic_sd.values()]]
    opt = torch.optim.Adam(params, lr=1e-3)
    for p in params:
        p.grad = torch.randn_like(p)
    opt.step()
    return {"actor_state_dict": actor_sd, "critic_state_dict": critic_sd, "optimizer_state_dict": opt.state_dict(),
            "iter": 7, "infos": {"iterations": 7}}


def actor_of(ckpt: dict, obs: ObsOptions):
    mlp = build_mlp(obs.dim, 12, HID)
    mlp.load_state_dict({k[4:]: v for k, v in ckpt["actor_state_dict"].items() if k.startswith("mlp.")})
    return mlp


def test_same_options_return_the_checkpoint_itself():
    ckpt = fake_checkpoint()
    out, src = adapt_checkpoint(ckpt, PAPER)
    assert out is ckpt and src == PAPER and checkpoint_obs(ckpt) == PAPER


def test_a_wider_observation_gives_the_same_actions_and_zero_new_weights():
    ckpt, dst = fake_checkpoint(), ObsOptions(8, True)
    out, src = adapt_checkpoint(ckpt, dst)
    assert src == PAPER and checkpoint_obs(out) == dst
    w = out["actor_state_dict"]["mlp.0.weight"]
    assert w.shape == (16, 79) and (w[:, 65:] == 0).all() and torch.equal(w[:, :65], ckpt["actor_state_dict"]["mlp.0.weight"])
    assert out["critic_state_dict"]["mlp.0.weight"].shape == (16, 82)
    old_obs = np.random.default_rng(0).normal(size=(6, 65)).astype(np.float32)
    new_obs = np.zeros((6, 79), np.float32)
    cols = column_map(dst, PAPER)  # where each paper entry sits in the wider layout
    new_obs[:, cols] = old_obs
    new_obs[:, 65:77] = np.random.default_rng(1).integers(0, 2, (6, 12))  # steps t+6..t+8: unseen so far
    new_obs[:, 77:79] = [0.6, 0.8]
    with torch.no_grad():
        a = double_pass(actor_of(ckpt, PAPER), torch.from_numpy(old_obs))
        b = double_pass(actor_of(out, dst), torch.from_numpy(new_obs))
    torch.testing.assert_close(a, b, rtol=0, atol=1e-6)
    assert ckpt["actor_state_dict"]["mlp.0.weight"].shape == (16, 65)  # the input was not modified


def test_adam_moments_follow_the_columns():
    ckpt, dst = fake_checkpoint(), ObsOptions(7, False)
    out, _ = adapt_checkpoint(ckpt, dst)
    n_actor = len(ckpt["actor_state_dict"])
    for idx in (1, n_actor):  # actor mlp.0.weight (after std_param), critic mlp.0.weight (after the actor's)
        before, after = ckpt["optimizer_state_dict"]["state"][idx], out["optimizer_state_dict"]["state"][idx]
        n_old = before["exp_avg"].shape[1]
        keep = n_old if idx == 1 else 65
        assert after["exp_avg"].shape[1] == n_old + 8
        assert torch.equal(after["exp_avg"][:, :keep], before["exp_avg"][:, :keep])
        assert (after["exp_avg"][:, 65:73] == 0).all()
        torch.testing.assert_close(after["exp_avg_sq"][:, 65:73],
                                   before["exp_avg_sq"].mean(dim=1, keepdim=True).expand(-1, 8))
    critic_sq = out["optimizer_state_dict"]["state"][n_actor]["exp_avg_sq"]
    torch.testing.assert_close(critic_sq[:, 73:76], ckpt["optimizer_state_dict"]["state"][n_actor]["exp_avg_sq"][:, 65:68])
    torch.optim.Adam([torch.nn.Parameter(v.clone()) for v in [*out["actor_state_dict"].values(),
                                                             *out["critic_state_dict"].values()]]
                     ).load_state_dict(out["optimizer_state_dict"])  # loads: every shape fits


def test_a_narrower_observation_drops_the_missing_columns():
    ckpt = fake_checkpoint(ObsOptions(8, True))
    out, src = adapt_checkpoint(ckpt, PAPER)
    assert src == ObsOptions(8, True)
    assert torch.equal(out["actor_state_dict"]["mlp.0.weight"], ckpt["actor_state_dict"]["mlp.0.weight"][:, :65])
    critic = ckpt["critic_state_dict"]["mlp.0.weight"]
    assert torch.equal(out["critic_state_dict"]["mlp.0.weight"], torch.cat([critic[:, :65], critic[:, 79:82]], 1))


def critic_of(ckpt: dict, obs: ObsOptions):
    mlp = build_mlp(obs.critic_dim, 1, HID)
    mlp.load_state_dict({k[4:]: v for k, v in ckpt["critic_state_dict"].items()})
    return mlp


def test_a_privileged_critic_starts_with_the_old_values_and_the_same_actor():
    ckpt, dst = fake_checkpoint(), ObsOptions(privileged_critic=True)
    out, src = adapt_checkpoint(ckpt, dst)
    assert src == PAPER and checkpoint_obs(out) == dst
    for k, v in ckpt["actor_state_dict"].items():
        assert torch.equal(out["actor_state_dict"][k], v)
    w = out["critic_state_dict"]["mlp.0.weight"]
    assert w.shape == (16, 84) and (w[:, 68:] == 0).all()
    assert torch.equal(w[:, :68], ckpt["critic_state_dict"]["mlp.0.weight"])
    old = np.random.default_rng(2).normal(size=(6, 68)).astype(np.float32)
    new = np.concatenate([old, np.random.default_rng(3).normal(size=(6, 16)).astype(np.float32)], axis=1)
    with torch.no_grad():
        a, b = critic_of(ckpt, PAPER)(torch.from_numpy(old)), critic_of(out, dst)(torch.from_numpy(new))
    torch.testing.assert_close(a, b, rtol=0, atol=1e-6)
    n_actor = len(ckpt["actor_state_dict"])
    sq = out["optimizer_state_dict"]["state"][n_actor]["exp_avg_sq"]
    torch.testing.assert_close(sq[:, 68:], ckpt["optimizer_state_dict"]["state"][n_actor]["exp_avg_sq"]
                               .mean(dim=1, keepdim=True).expand(-1, 16))
    back, src = adapt_checkpoint(out, PAPER)  # and without it again: the columns are dropped
    assert src == dst and torch.equal(back["critic_state_dict"]["mlp.0.weight"], ckpt["critic_state_dict"]["mlp.0.weight"])


def test_critic_widths_that_two_layouts_share_are_told_apart_by_the_actor():
    assert ObsOptions(9).critic_dim == ObsOptions(privileged_critic=True).critic_dim == 84
    assert checkpoint_obs(fake_checkpoint(ObsOptions(9))) == ObsOptions(9)
    assert checkpoint_obs(fake_checkpoint(ObsOptions(privileged_critic=True))) == ObsOptions(privileged_critic=True)
    bad = fake_checkpoint()
    bad["critic_state_dict"] = fake_checkpoint(ObsOptions(6))["critic_state_dict"]
    with pytest.raises(ValueError, match="not one observation layout"):
        checkpoint_obs(bad)
