"""Closed loop: execute a run's templates in the simulator with the shipped controller."""

from __future__ import annotations

from pathlib import Path

from saytap_eval.experiment.batch import simulate_records
from saytap_eval.paths import policy_dir
from saytap_eval.sim.controllers.default import DEFAULT_FILE


def add_closed_loop(records: list[dict], out: Path, seconds: float, say=print, dynamics: str = "nominal",
                    policy=None, seed: int = 0) -> list[dict]:
    """Add simulation results to each valid trial (needs the shipped policy and mujoco).

    Args:
        records: the run's trial records; every valid template is executed, in one batch.
        out: the run folder (``sim_series.npz`` goes there).
        seconds: the rollout length.
        say: progress messages.
        dynamics: a dynamics preset name (``saytap-eval simulate --dynamics list``).
        policy: the controller (a loaded ``Policy``, e.g. from ``run --policy``); None is the shipped default.
        seed: the initial-state seed (``RunConfig.sim_seed``).
    """
    if policy is None and not (policy_dir() / DEFAULT_FILE).exists():
        say("closed loop skipped: no trained controller in policy/")
        return records

    return simulate_records(records, out, seconds, say=say, dynamics=dynamics, policy=policy, seed=seed)
