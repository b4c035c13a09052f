"""The policy boundary: a small abstract class, the shipped MLP controller, and the double pass.

The controller is an MLP 65 -> [512, 256, 128] -> 12 with ELU (paper Sec. 3.2), used through
the double pass a = 0.5 * [pi(s) + f_act(pi(f_obs(s)))]. torch is imported only here, lazily.
"""

from __future__ import annotations

import abc
from pathlib import Path

import numpy as np

from ..paths import policy_dir
from .mirror import ACT_DIM, JOINT_PERM, JOINT_SIGN, OBS_DIM, OBS_PERM, OBS_SIGN

HIDDEN = (512, 256, 128)


class Policy(abc.ABC):
    """Maps a batch of observations (N, 65) to actions (N, 12)."""

    name = "policy"

    @abc.abstractmethod
    def act(self, obs: np.ndarray) -> np.ndarray:
        """Deterministic actions for a batch of observations."""

    def describe(self) -> dict:
        return {"policy": self.name}


class ZeroPolicy(Policy):
    """Holds the default pose (action 0). A test double and a reference point in benchmarks."""

    name = "zero"

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((len(obs), ACT_DIM), dtype=np.float32)


def build_mlp(in_dim: int = OBS_DIM, out_dim: int = ACT_DIM, hidden=HIDDEN):
    import torch.nn as nn

    layers, d = [], in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ELU()]
        d = h
    layers.append(nn.Linear(d, out_dim))
    return nn.Sequential(*layers)


def double_pass(mlp, obs):
    """a = 0.5 * [pi(s) + f_act(pi(f_obs(s)))] on torch tensors."""
    import torch

    perm_o = torch.as_tensor(OBS_PERM, device=obs.device)
    sign_o = torch.as_tensor(OBS_SIGN, dtype=obs.dtype, device=obs.device)
    perm_a = torch.as_tensor(JOINT_PERM, device=obs.device)
    sign_a = torch.as_tensor(JOINT_SIGN, dtype=obs.dtype, device=obs.device)
    mirrored = mlp(obs[..., perm_o] * sign_o)
    return 0.5 * (mlp(obs) + mirrored[..., perm_a] * sign_a)


class MLPPolicy(Policy):
    """The trained controller shipped in ``policy/policy.pt`` (weights of the MLP only)."""

    name = "mlp"

    def __init__(self, path: str | Path | None = None):
        import torch

        self.path = Path(path or policy_dir() / "policy.pt")
        if not self.path.exists():
            raise FileNotFoundError(f"no trained controller at {self.path}; train one with `saytap-eval train`")
        blob = torch.load(self.path, map_location="cpu", weights_only=False)
        self.meta = blob.get("meta", {})
        self.mlp = build_mlp(hidden=tuple(blob.get("hidden", HIDDEN)))
        self.mlp.load_state_dict(blob["mlp"])
        self.mlp.eval()
        self._torch = torch

    def act(self, obs: np.ndarray) -> np.ndarray:
        torch = self._torch
        with torch.inference_mode():
            x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
            return double_pass(self.mlp, x).numpy()

    def describe(self) -> dict:
        return {"policy": self.name, "path": str(self.path), **{k: v for k, v in self.meta.items() if k != "config"}}


def shipped_policy() -> Policy:
    return MLPPolicy()
