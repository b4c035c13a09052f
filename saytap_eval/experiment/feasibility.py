"""Was it the model or the robot? Every checker-accepted template walked by the reference controller too.

The reference (``mpc``, a model-based controller that takes the contact schedule as its input,
issue 19) is the closed loop's upper bound: a template it walks in a way the command's own checker
accepts is walkable, so when the learned controller did not realize it, the learned controller
failed; a template the reference does not walk either is labelled unwalkable (by the reference's
measure: its model and force limits, see its card). Per trial ``feasibility`` is one of:

- ``walked``: the learned controller realized it (realized verdict correct);
- ``declined``: the learned controller stood on it by its envelope (``sim/controllers/envelope.py``);
- ``controller_failed``: the reference realized it, the learned controller did not;
- ``unwalkable``: neither did.

Only accepted templates are walked by the reference (a rejected answer is wrong before any robot
moves); identical templates give identical rollouts, so each distinct (template, velocity) runs once.
"""

from __future__ import annotations

import time

from saytap_eval.language.realized import realized_fields
from saytap_eval.language.template import Template
from saytap_eval.sim.controllers.base import Controller
from saytap_eval.sim.rollout import simulate

WALKED, CONTROLLER_FAILED, UNWALKABLE, DECLINED = "walked", "controller_failed", "unwalkable", "declined"
REFERENCE_FIELDS = ("status", "fell", "contact_agreement", "contact_kappa", "mean_vx", "vx_error")


def label(learned_verdict: str | None, reference_verdict: str | None, declined: bool = False) -> str:
    """The feasibility label of one accepted trial from its two realized verdicts."""
    if learned_verdict == "correct":
        return WALKED
    if declined:
        return DECLINED
    return CONTROLLER_FAILED if reference_verdict == "correct" else UNWALKABLE


def add_reference(records: list[dict], seconds: float, reference: Controller, dynamics: str = "nominal",
                  seed: int = 0, say=print) -> list[dict]:
    """Walk every accepted, executed template with ``reference``; add ``reference`` and ``feasibility``.

    Args:
        records: the run's trial records after the learned controller's closed loop (``sim`` set).
        seconds: the rollout length (the learned controller's, so the two are comparable).
        reference: the reference controller (loaded once by the experiment).
        dynamics: the same preset the learned controller ran on.
        seed: the same initial-state seed.
        say: progress messages.
    """
    accepted = [i for i, r in enumerate(records)
                if r.get("verdict") == "correct" and r.get("template") and r.get("sim")]
    keys: dict[tuple, int] = {}
    for i in accepted:
        keys.setdefault((tuple(records[i]["template"]), float(records[i]["velocity"])), len(keys))
    say(f"reference: walking {len(keys)} distinct accepted templates ({len(accepted)} trials) for {seconds:g} s "
        f"each with {reference.describe().get('policy')}")
    templates = [Template.from_rows(list(rows), v) for rows, v in keys]
    t0 = time.perf_counter()
    results = simulate(templates, reference, seconds=seconds, seed=seed, dynamics=dynamics) if templates else []
    if templates:
        say(f"reference: {len(templates)} templates x {seconds:g} s walked in {time.perf_counter() - t0:.0f} s")
    out = [dict(r) for r in records]
    meta = reference.describe()
    for i in accepted:
        j = keys[(tuple(records[i]["template"]), float(records[i]["velocity"]))]
        res, t = results[j], templates[j]
        real = realized_fields(records[i]["command"], res.realized, res.vx, t.T, res.fell, res.steps)
        ref = {k: res.as_dict().get(k) for k in REFERENCE_FIELDS}
        # the settings' id (the full settings are in summary.json's "controller_settings"): a run's reference
        # columns name what walked them, whatever the reference's defaults are when it is read
        out[i]["reference"] = dict(ref, controller=meta.get("policy"), settings_id=meta.get("settings_id"), **real)
        out[i]["feasibility"] = label(records[i]["sim"].get("realized_verdict"), real["realized_verdict"],
                                      bool(records[i]["sim"].get("declined")))
    return out
