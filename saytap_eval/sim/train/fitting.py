"""Fitting a distillation's student and measuring it between rounds (issue 20; ``distill.py`` runs them).

:func:`fit` is the student's supervised step: Adam on the MSE between the student's double pass
(``controllers.policy.double_pass``, as the shipped controllers act) and the teacher's labels,
clipped to ``max_label``. :func:`quick_eval` is the learning curve's point after each round: a few
fixed draws of every wide family, nominal, seed 0 (the card measures the final student).

torch and mujoco are imported inside the functions, not at import.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from saytap_eval.sim.train.distill import DistillConfig


def fit(mlp, optim, obs: np.ndarray, act: np.ndarray, cfg: DistillConfig, rng: np.random.Generator) -> float:
    """``cfg.epochs`` passes of Adam on the MSE between the double pass and the labels; the last epoch's loss."""
    import torch

    from saytap_eval.sim.controllers.policy import double_pass

    x_all = torch.as_tensor(obs)
    y_all = torch.as_tensor(np.clip(act, -cfg.max_label, cfg.max_label))
    loss_sum = 0.0
    for _ in range(cfg.epochs):
        order = torch.as_tensor(rng.permutation(len(obs)))
        loss_sum, n = 0.0, 0
        for start in range(0, len(order), cfg.batch_size):
            idx = order[start:start + cfg.batch_size]
            loss = torch.nn.functional.mse_loss(double_pass(mlp, x_all[idx], cfg.sim.obs.actor), y_all[idx])
            optim.zero_grad()
            loss.backward()
            optim.step()
            loss_sum += loss.item() * len(idx)
            n += len(idx)
        loss_sum /= max(1, n)
    return loss_sum


def quick_eval(student_path: Path, seconds: float = 5.0, per_family: int = 4) -> dict:
    """The student on a few fixed draws of every wide family (nominal, seed 0): agreement and falls."""
    from saytap_eval.sim import patterns
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import simulate

    rng = np.random.default_rng(12345)
    fams = [f for f in patterns.families("wide") for _ in range(per_family)]
    temps = [patterns.draw("wide", f, rng) for f in fams]
    res = simulate(temps, MLPPolicy(student_path), seconds=seconds, seed=0)
    out = {"eval_agreement": float(np.mean([r.contact_agreement for r in res])),
           "eval_falls": float(np.mean([r.fell for r in res]))}
    for f in dict.fromkeys(fams):
        out[f"eval_{f.lower()}"] = float(np.mean([r.contact_agreement for r, g in zip(res, fams) if g == f]))
    return out
