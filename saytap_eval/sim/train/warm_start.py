"""Start a run with other observation options from another run's checkpoint (issue 9 ablations).

An ablation of the look-ahead or the phase input should start from the same point as its baseline
(controller v2 is itself fine-tuned from the paper controller's checkpoint), but the input layers
of that checkpoint's actor and critic have the old width. ``adapt_checkpoint`` re-indexes their
columns by meaning (``obs.column_map``): an entry both layouts have keeps its weights, an entry new
to the target (steps t+6.. of a longer window, the phase) starts with zero weights, so the adapted
actor computes exactly the old controller's actions (double pass included: the mirror maps shared
entries alike in both layouts) until training gives the new inputs a use. A narrower target drops
the missing entries' columns. Adam's moments follow the columns; a new column's second moment is
its row's mean over the old columns, so its first updates are as large as its neighbours' rather
than lr-sized jumps from a zero estimate.

The privileged critic (``ObsOptions.privileged_critic``) is handled alike: its columns are new to a
checkpoint without it, so they start at zero weight and the critic's values are the old ones at the
start, while the actor is copied unchanged.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.controllers.policy import safe_torch_load
from saytap_eval.sim.obs import ObsOptions, column_map

FIRST = "mlp.0.weight"  # the input layer of rsl_rl's MLPModel (actor and critic)


def checkpoint_obs(ckpt: dict) -> ObsOptions:
    """The observation options an rsl_rl checkpoint was trained with (from its actor's and critic's input widths).

    The actor's width gives the look-ahead and phase; the critic's then says whether it was privileged
    (the critic's width alone is ambiguous: a privileged critic can be as wide as a longer window's plain one).
    Widths cannot show an observation history (``ObsOptions.obs_history``): read so, a checkpoint
    with one is refused or mistaken for another layout: starting from one is not supported.
    """
    width = int(ckpt["actor_state_dict"][FIRST].shape[1])
    obs = ObsOptions.from_width(width)
    critic = int(ckpt["critic_state_dict"][FIRST].shape[1])
    for opts in (obs, replace(obs, privileged_critic=True)):
        if critic == opts.critic_dim:
            return opts
    raise ValueError(f"actor input {width} and critic input {critic} are not one observation layout")


def remap_columns(w, cols: np.ndarray, fill=None):
    """Columns of ``w`` (out, in) re-indexed by ``cols`` (-1: a new column, zero or ``fill`` per row)."""
    import torch

    out = torch.zeros((w.shape[0], len(cols)), dtype=w.dtype)
    keep = torch.as_tensor(np.flatnonzero(cols >= 0))
    out[:, keep] = w[:, torch.as_tensor(cols[cols >= 0])]
    if fill is not None:
        new = torch.as_tensor(np.flatnonzero(cols < 0))
        out[:, new] = fill[:, None].to(w.dtype)
    return out


def adapt_checkpoint(ckpt: dict, dst: ObsOptions) -> tuple[dict, ObsOptions]:
    """``ckpt`` (rsl_rl 5.x: actor, critic and optimizer state dicts) for observation ``dst``, and its own options.

    Returns the checkpoint itself when its options already are ``dst``; otherwise a copy whose input
    layers and their Adam moments are re-indexed (see the module docstring).
    """
    src = checkpoint_obs(ckpt)
    if src == dst:
        return ckpt, src
    out = dict(ckpt)
    opt = ckpt.get("optimizer_state_dict")
    n_params = len(ckpt["actor_state_dict"]) + len(ckpt["critic_state_dict"])
    if opt is not None and len(opt["param_groups"][0]["params"]) != n_params:
        raise ValueError("the optimizer state does not list the actor's and critic's parameters in order; "
                         "cannot adapt it to another observation")
    state = dict(opt["state"]) if opt is not None else {}
    offset = 0
    for key, critic in (("actor_state_dict", False), ("critic_state_dict", True)):
        sd = dict(ckpt[key])
        cols = column_map(src, dst, critic)
        old = sd[FIRST]
        sd[FIRST] = remap_columns(old, cols)
        out[key] = sd
        idx = offset + list(ckpt[key]).index(FIRST)  # parameters are in state-dict order (PPO chains actor, critic)
        if idx in state:
            st = dict(state[idx])
            if tuple(st["exp_avg"].shape) != tuple(old.shape):
                raise ValueError(f"optimizer state {idx} has shape {tuple(st['exp_avg'].shape)}, not the input "
                                 f"layer's {tuple(old.shape)}")
            st["exp_avg"] = remap_columns(st["exp_avg"], cols)
            st["exp_avg_sq"] = remap_columns(st["exp_avg_sq"], cols, fill=st["exp_avg_sq"].mean(dim=1))
            state[idx] = st
        offset += len(ckpt[key])
    if opt is not None:
        out["optimizer_state_dict"] = {**opt, "state": state}
    return out, src


class CheckpointError(UsageError):
    """A ``--init-from`` or resumed ``checkpoint.pt`` that is not an rsl_rl checkpoint (exit 2, file named)."""


def load_checkpoint(path: Path) -> dict:
    """An rsl_rl checkpoint, loaded with ``weights_only=True`` (never ``runner.load``, which unpickles anything).

    rsl_rl 5.x writes only state dicts, the iteration and plain ``infos``, so nothing is lost.
    """
    ckpt = safe_torch_load(path, "an rsl_rl training checkpoint", CheckpointError)
    if not isinstance(ckpt, dict) or not all(isinstance(ckpt.get(k), dict) for k in ("actor_state_dict",
                                                                                   "critic_state_dict")):
        raise CheckpointError(f"{path}: not an rsl_rl training checkpoint (no actor and critic state dicts)")
    if not isinstance(ckpt.get("infos") or {}, dict):
        raise CheckpointError(f"{path}: its 'infos' is not a table")
    return ckpt


def load_into(runner, ckpt: dict) -> dict:
    """Load a checkpoint already read by :func:`load_checkpoint` into an ``OnPolicyRunner``, as
    ``runner.load`` does after its own (unsafe) read; returns its ``infos``."""
    if runner.alg.load(ckpt, None, True):
        runner.current_learning_iteration = ckpt["iter"]
    return ckpt.get("infos") or {}


def load_start(runner, path: Path, dst: ObsOptions) -> tuple[dict, ObsOptions]:
    """Load ``path`` into an rsl_rl ``OnPolicyRunner`` as ``runner.load`` does, adapted to ``dst`` first.

    Returns the checkpoint's ``infos`` and the observation options it was trained with.
    """
    ckpt = load_checkpoint(path)
    try:
        ckpt, src = adapt_checkpoint(ckpt, dst)
    except (KeyError, IndexError, TypeError, AttributeError, ValueError) as exc:
        raise CheckpointError(f"{path}: not a checkpoint this run can start from ({type(exc).__name__}: "
                              f"{str(exc)[:160]})") from None
    return load_into(runner, ckpt), src
