"""The learned controllers: the shipped MLP policies, their weights and the double pass.

The controller is an MLP 65 -> [512, 256, 128] -> 12 with ELU (paper Sec. 3.2), used through
the double pass a = 0.5 * [pi(s) + f_act(pi(f_obs(s)))]. torch is imported only here, lazily.
A controller trained with other observation options (``obs.ObsOptions``: look-ahead, phase input)
states them in its ``meta["config"]``; ``Policy.obs`` carries them to the evaluation, which builds
its environment to match (``evaluate.rollout``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from saytap_eval.errors import UsageError
from saytap_eval.sim.controllers import envelope as envelopes
from saytap_eval.sim.controllers.base import Policy
from saytap_eval.sim.controllers.default import default_policy_path
from saytap_eval.sim.mirror import ACT_DIM, JOINT_PERM, JOINT_SIGN, OBS_DIM, obs_perm_and_sign
from saytap_eval.sim.obs import ObsOptions

HIDDEN = (512, 256, 128)


def build_mlp(in_dim: int = OBS_DIM, out_dim: int = ACT_DIM, hidden=HIDDEN):
    import torch.nn as nn

    layers, d = [], in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ELU()]
        d = h
    layers.append(nn.Linear(d, out_dim))
    return nn.Sequential(*layers)


def double_pass(mlp, obs, opts: ObsOptions | None = None):
    """a = 0.5 * [pi(s) + f_act(pi(f_obs(s)))] on torch tensors.

    ``opts`` are the observation's options; None reads them from the width, which holds for every
    observation without a history (``ObsOptions.obs_history``: a width cannot say it has one).
    """
    import torch

    opts = opts or ObsOptions.from_width(obs.shape[-1])
    if opts.dim != obs.shape[-1]:
        raise ValueError(f"observations are {obs.shape[-1]} wide, but {opts.describe()} gives {opts.dim}")
    perm, sign = obs_perm_and_sign(opts)
    perm_o = torch.tensor(perm, device=obs.device)  # a copy: the cached arrays are read-only
    sign_o = torch.tensor(sign, dtype=obs.dtype, device=obs.device)
    perm_a = torch.as_tensor(JOINT_PERM, device=obs.device)
    sign_a = torch.as_tensor(JOINT_SIGN, dtype=obs.dtype, device=obs.device)
    mirrored = mlp(obs[..., perm_o] * sign_o)
    return 0.5 * (mlp(obs) + mirrored[..., perm_a] * sign_a)


class PolicyLoadError(UsageError):
    """A ``--policy`` file that is not controller weights (exit 2; the message names the file)."""


# The shipped controllers are under 1 MiB and a training checkpoint about 5 MiB; a file past this
# is not ours, and torch would read all of it into memory before looking.
MAX_WEIGHTS_BYTES = 256 * 1024 * 1024


def safe_torch_load(path: Path, what: str = "a controller weights file", error: type[Exception] | None = None):
    """``torch.load(path, weights_only=True)`` of a file at most MAX_WEIGHTS_BYTES: the one load path.

    ``weights_only=True`` unpickles only tensors and plain containers, so a crafted pickle cannot run
    code; every failure is one ``error`` (default PolicyLoadError, exit 2) naming the file.
    """
    import torch

    error = error or PolicyLoadError
    try:
        size = Path(path).stat().st_size
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if size > MAX_WEIGHTS_BYTES:
        raise error(f"{path}: {size} bytes is larger than {what} can be (at most {MAX_WEIGHTS_BYTES})")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a truncated, empty, foreign or crafted file: torch raises many kinds
        # torch's message is a page long; its "WeightsUnpickler error:" line says what was refused
        why = next((ln.split("WeightsUnpickler error:", 1)[1].strip() for ln in str(exc).splitlines()
                    if "WeightsUnpickler error:" in ln), "")
        if "Unsupported global" in why or "Unsupported operand" in why:
            raise error(f"{path}: refused: it holds objects other than weights, and loading them could "
                        f"run code ({why.split('. ')[0][:160]})") from None
        if why:
            raise error(f"{path}: not {what} (unpickling failed: {why[:160]})") from None
        raise error(f"{path}: not {what} ({type(exc).__name__}: "
                    f"{str(exc).splitlines()[0][:160] if str(exc) else 'unreadable'})") from None


def load_weights(path: Path) -> dict:
    """A controller file's content, loaded without running any code (:func:`safe_torch_load`).

    Anything but weights is refused with a PolicyLoadError. The file is
    ``{"mlp": state_dict, "hidden": [512, 256, 128], "meta": {...plain values...}}``.
    """
    import torch

    blob = safe_torch_load(path)
    if not isinstance(blob, dict) or not isinstance(blob.get("mlp"), dict) or not all(
            isinstance(v, torch.Tensor) for v in blob["mlp"].values()):
        raise PolicyLoadError(f"{path}: not a controller weights file (expected a dict with an 'mlp' state dict)")
    hidden = blob.get("hidden", HIDDEN)
    if not isinstance(hidden, (list, tuple)) or not all(isinstance(h, int) and h > 0 for h in hidden):
        raise PolicyLoadError(f"{path}: 'hidden' must be a list of layer sizes, found {hidden!r}")
    if not isinstance(blob.get("meta", {}), dict):
        raise PolicyLoadError(f"{path}: 'meta' must be a dict")
    return blob


class MLPPolicy(Policy):
    """A trained controller's MLP (``policy/<name>/policy.pt``; None: the default, policy/default.toml).

    An ``envelope.json`` beside the weights (``envelope.py``) makes it decline the templates of the
    cells it names: :meth:`declines` says which, and the rollout walks them as a stand.
    ``envelope=False`` ignores the file (to measure the controller's own falls, as the envelope's writer does);
    an :class:`~saytap_eval.sim.controllers.envelope.Envelope` is used instead of the file (the writer's check).
    """

    name = "mlp"

    def __init__(self, path: str | Path | None = None, envelope: bool | envelopes.Envelope = True):
        import torch

        self.path = Path(path) if path else default_policy_path()
        if not self.path.exists():
            raise FileNotFoundError(f"no trained controller at {self.path}; train one with `saytap-eval train`")
        blob = load_weights(self.path)
        self.meta = blob.get("meta", {})
        self.obs = policy_obs(self.path, self.meta, blob["mlp"])
        self.mlp = build_mlp(in_dim=self.obs.dim, hidden=tuple(blob.get("hidden", HIDDEN)))
        try:
            self.mlp.load_state_dict(blob["mlp"])
        except (RuntimeError, TypeError, ValueError) as exc:
            raise PolicyLoadError(f"{self.path}: the weights do not fit the controller MLP "
                                  f"({str(exc).splitlines()[0][:200]})") from None
        self.mlp.eval()
        self._torch = torch
        if isinstance(envelope, envelopes.Envelope):
            self.envelope = envelope
        else:
            self.envelope = envelopes.beside(self.path) if envelope else None

    def declines(self, template) -> envelopes.Decline | None:
        """Why the envelope declines ``template`` (``Envelope.declines``: its cell, and the ground), else None."""
        return self.envelope.declines(template) if self.envelope is not None else None

    def act(self, obs: np.ndarray) -> np.ndarray:
        torch = self._torch
        with torch.inference_mode():
            x = torch.as_tensor(np.asarray(obs, dtype=np.float32))
            return double_pass(self.mlp, x, self.obs).numpy()

    def describe(self) -> dict:
        out = {"policy": self.name, "path": str(self.path), **{k: v for k, v in self.meta.items() if k != "config"}}
        if not self.obs.is_paper:  # the paper's observation goes unsaid, as it did before the options existed
            out["obs"] = self.obs.as_dict()
        if self.envelope is not None:
            out["declines"] = sorted(c.name for c in self.envelope.declined)
            out["envelope"] = self.envelope.grounds()
        return out


def policy_obs(path: Path, meta: dict, state_dict: dict) -> ObsOptions:
    """The observation options a weights file states, checked against its first layer's width.

    A file without the fields (every controller trained before they existed) means the paper's.
    """
    try:
        obs = ObsOptions.from_config(meta.get("config")).actor  # a privileged critic is not in the weights
    except (TypeError, ValueError) as exc:
        raise PolicyLoadError(f"{path}: bad observation options in meta['config'] ({exc})") from None
    first = state_dict.get("0.weight")
    if first is not None and first.ndim == 2 and first.shape[1] != obs.dim:
        raise PolicyLoadError(f"{path}: the first layer takes {first.shape[1]} inputs, but the stated observation "
                              f"options ({obs.describe()}) give {obs.dim}")
    return obs


def shipped_policy() -> Policy:
    return MLPPolicy()
