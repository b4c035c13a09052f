"""The closed-loop regression baseline (issue 21): a seeded handful of accepted templates from the
shipped recordings, run for a few seconds with the default controller; their realized verdicts and
contact agreement are stored in ``tests/baselines/closed_loop.json`` and checked by
``tests/experiment/test_closed_loop_regression.py``.

Write (or rewrite, after a change to the controller, the simulator or the judge that the test
reports) the baseline with::

    .venv/bin/python tests/baselines/closed_loop_regression.py

The cases are drawn once, here, with ``SEED`` from the accepted, distinct (interface, command,
velocity, template) of the free-text recordings, one per interface first, and stored with their
recorded key, so the test replays exactly those answers; the test fails if one of them is no longer
accepted (the judge moved: rewrite the baseline and say why in the commit).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from saytap_eval.harness.recordings import find_set
from saytap_eval.language.commands import get_command
from saytap_eval.language.judge import evaluate, judge_version
from saytap_eval.language.realized import realized_fields

BASELINE = Path(__file__).with_name("closed_loop.json")
SEED = 21
CASES = 6
SECONDS = 3.0
AGREEMENT_TOLERANCE = 0.02
"""How far a case's contact agreement may move from the baseline (MuJoCo builds differ in the last bits)."""


def recorded_answers() -> list[dict]:
    folder = find_set(None).folder
    return [json.loads(x) for x in (folder / "answers.jsonl").read_text().splitlines()]


def judged(line: dict):
    return evaluate(line["interface"], get_command(line["command"]), line["text"], seed=line["seed"])


def draw(n: int = CASES, seed: int = SEED) -> list[dict]:
    """``n`` accepted, distinct free-text answers: one per interface (in a seeded order), then any."""
    rng = np.random.default_rng(seed)
    seen, pool = set(), []
    for line in recorded_answers():
        if line.get("structured"):
            continue
        ev = judged(line)
        key = (line["interface"], line["command"], ev.template.velocity if ev.template else None,
               tuple(ev.template.rows()) if ev.template else None)
        if ev.verdict == "correct" and key not in seen:
            seen.add(key)
            pool.append(line)
    order = [pool[i] for i in rng.permutation(len(pool))]
    picked, interfaces = [], set()
    for line in order:  # one per interface first, then the rest of the seeded order
        if line["interface"] not in interfaces:
            picked.append(line)
            interfaces.add(line["interface"])
    picked += [x for x in order if x not in picked][: max(0, n - len(picked))]
    return picked[:n]


def run_cases(lines: list[dict], seconds: float = SECONDS) -> list[dict]:
    """Judge each recorded answer, run its template with the default controller, judge the motion."""
    from saytap_eval.sim.controllers.names import resolve_controller
    from saytap_eval.sim.rollout import simulate

    evs = [judged(x) for x in lines]
    results = simulate([e.template for e in evs], resolve_controller(), seconds=seconds, seed=0)
    out = []
    for line, ev, res in zip(lines, evs, results):
        real = realized_fields(line["command"], res.realized, res.vx, ev.template.T, res.fell, res.steps,
                               declined=res.declined)
        out.append({"key": line["key"], "interface": line["interface"], "command": line["command"],
                    "trial": line["trial"], "verdict": ev.verdict, "template": ev.template.rows(),
                    "velocity": ev.template.velocity, "fell": bool(res.fell),
                    "contact_agreement": res.contact_agreement, "realized_verdict": real["realized_verdict"],
                    "realized_reason": real["realized_reason"]})
    return out


def main() -> int:
    cases = run_cases(draw())
    body = {"about": "written by tests/baselines/closed_loop_regression.py; checked by "
                     "tests/experiment/test_closed_loop_regression.py",
            "judge_version": judge_version(), "seed": SEED, "seconds": SECONDS, "controller": "default",
            "agreement_tolerance": AGREEMENT_TOLERANCE, "cases": cases}
    BASELINE.write_text(json.dumps(body, indent=1) + "\n")
    for c in cases:
        print(f"{c['interface']:<9} {c['command']:>2} trial {c['trial']}: agreement {c['contact_agreement']:.3f}, "
              f"realized {c['realized_verdict']}: {c['realized_reason'][:90]}")
    print(f"baseline written: {BASELINE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
