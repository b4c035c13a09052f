"""Closed loop for a whole run: every valid template of the run, executed at once (one robot each).

Every answer that parsed into a valid template is executed, right or wrong: that is what a robot
would do with it. The summary reports closed-loop figures over the accepted (checker-correct)
trials and over all executed ones. Time series go to ``sim_series.npz`` for the report.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from saytap_eval.language.judge import trial_key
from saytap_eval.language.realized import realized_fields
from saytap_eval.language.template import Template
from saytap_eval.runs.folder import write_series
from saytap_eval.sim import metrics as M
from saytap_eval.sim.controllers.policy import MLPPolicy
from saytap_eval.sim.rollout import simulate


@contextmanager
def _progress_bar():
    """A bar over simulated control steps on an interactive stderr (the batch runs all templates at once)."""
    if not sys.stderr.isatty():
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(desc="closed loop", unit="step", file=sys.stderr, leave=False)

    def update(done: int, horizon: int) -> None:
        bar.total = horizon
        bar.n = done
        bar.refresh()

    try:
        yield update
    finally:
        bar.close()


def simulate_records(records: list[dict], out: Path, seconds: float, say=print, policy=None, seed: int = 0,
                     dynamics: str = "nominal") -> list[dict]:

    policy = policy or MLPPolicy()
    todo = [i for i, r in enumerate(records) if r.get("status") == "ok" and r.get("template")]
    say(f"closed loop: executing {len(todo)} templates for {seconds:g} s each with {policy.describe().get('policy')}"
        f", dynamics {dynamics}")
    templates = [Template.from_rows(records[i]["template"], records[i]["velocity"]) for i in todo]
    # one batched rollout (dynamics: a preset name of sim/dynamics.py, resolved there)
    with _progress_bar() as progress:
        results = simulate(templates, policy, seconds=seconds, seed=seed, progress=progress,
                           dynamics=dynamics) if templates else []
    steps = int(round(seconds * 50))
    vx = np.full((len(todo), steps), np.nan, dtype=np.float32)
    desired = np.zeros((len(todo), 4, steps), dtype=np.uint8)
    realized = np.zeros((len(todo), 4, steps), dtype=np.uint8)
    keys = []
    out_records = [dict(r) for r in records]
    for j, (i, res) in enumerate(zip(todo, results)):
        out_records[i]["sim"] = res.as_dict()
        # the stronger chance level beside agreement (issue 21): the best constant contact per foot, whole horizon
        best = M.best_constant_agreement(M.desired_series(templates[j].pattern, res.horizon_steps or steps)[None])[0]
        out_records[i]["sim"]["best_constant_agreement"] = round(float(best), 4)
        # what the robot did, judged by the command's own checker (saytap_eval/language/realized.py)
        out_records[i]["sim"].update(realized_fields(records[i]["command"], res.realized, res.vx, templates[j].T,
                                                     res.fell, res.steps, declined=res.declined))
        vx[j, : res.steps] = res.vx
        desired[j, :, : res.steps] = res.desired
        realized[j, :, : res.steps] = res.realized
        keys.append(trial_key(records[i]["interface"], records[i]["command"], records[i]["trial"]))
    write_series(out, keys, vx, desired, realized)
    meta = policy.describe()
    for r in out_records:
        r["controller"] = {k: meta.get(k) for k in ("policy", "path", "iterations", "env_steps")}
        if meta.get("settings_id"):  # the reference as the run's controller: which settings
            r["controller"]["settings_id"] = meta["settings_id"]
        if meta.get("declines"):  # a controller with an envelope: the cells it stands on
            r["controller"]["declines"] = meta["declines"]
        if meta.get("envelope"):  # and every other ground it stands on (unseen cells, T range, novelty)
            r["controller"]["envelope"] = meta["envelope"]
    return out_records
