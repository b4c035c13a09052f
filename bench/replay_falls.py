"""How a controller falls on the replayed answers: trunk height and tilt before each fall (issue 20).

A fall is the trunk below ``SimConfig.min_height`` (0.25 m, paper App. C.3). This takes the
checker-accepted trials a replay run folder records as fallen (``bench/replay_controllers.py``'s
folders; every ``FOLDER`` given), walks their templates again with each ``--policy`` (and with
``--reference``, the reference MPC) (10 s,
nominal, seed 0: the replay's rollout) and prints, per template and controller, the step of the
fall, the trunk's lowest height, the largest tilt of its up axis and the tilt ``--before`` steps
ahead of the fall: whether a fall is a tip-over or a landing that sinks, and whether a tilt guard
could see it coming (a policy observes the tilt through gravity, not the height). ``--flight-cap K`` walks each
template with its flights cut to K columns (``schedule.limit_flights``, pronks included) as a
third question: whether the flight's length is what fells it. ``--seeds N`` walks each distinct
template of the list again under the initial-state seeds 1..N-1 (``saytap-eval run --sim-seed``;
seed 0's walk is the one above) and counts, per controller, the seeds of 0..N-1 it falls under:
whether a fall is the template's or one initial state's.

``--reference-falls`` adds the accepted trials the reference fell on in the same folders (``saytap-eval
run`` records the reference's walk per trial unless ``--no-reference``; ``replay_controllers.py``
folders have it with ``--reference``), so that a fix for
the reference's falls and one for the controller's are measured on one list. ``--set
NAME=FIELD=VALUE[,...]`` walks the list with the reference at those ``MPCParams`` (over its defaults,
or with ``--base teacher`` over the distillation teacher's, as ``bench/mpc_params.py``), each
setting a controller of its own; every controller walked ends with a count line (how many of the
list it fell on, and which).

Usage::

    python bench/replay_falls.py /work/scratch/replay-final/dagger-keep-ppo-fitmf8-8r{,-structured} \\
        --policy 8r=bench/students/dagger-keep-ppo-fitmf8-8r/policy.pt --policy v4=policy/v4/policy.pt \\
        [--flight-cap 8 --flight-cap 4] [--seeds 20]
    saytap-eval run --model replay --interface all --answer-format both --controller student \\
        --out runs/replay-fall/student --no-report --no-clips
    python bench/replay_falls.py runs/replay-fall/student{,-structured} --reference-falls --base teacher \\
        --set ms=flight_legs=True,max_stroke=0.22 --set ft=flight_legs=True,max_stroke=0.22,flight_tuck=0.03
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import named_policies  # noqa: E402
from mpc_params import BASES, build_settings  # noqa: E402  (the same settings)
from replay_controllers import executed  # noqa: E402

from saytap_eval.language.template import Template
from saytap_eval.runs.folder import is_run_folder


def fallen_accepted(trials, reference: bool = False) -> list[tuple[str, Template]]:
    """(label, template) of every checker-accepted trial of ``trials`` (the run folders as the
    replay's tally reads them, ``replay_controllers.executed``) recorded as fallen, in file order;
    with ``reference``, also those the reference fell on (its verdict in the record's ``extra``),
    labelled with who fell."""
    out = []
    for fmt, r in trials:
        ref = bool(((r.extra or {}).get("reference") or {}).get("fell"))
        own = r.sim["status"] == "fell"
        if r.verdict != "correct" or not r.template or not (own or (reference and ref)):
            continue
        who = ("" if not reference else " (both fell)" if own and ref else " (the reference fell)" if ref
               else " (the controller fell)")
        out.append((f"{r.interface} {r.command}/{r.trial}{'' if fmt == 'free' else ' ' + fmt}{who}",
                    Template.from_rows(r.template, r.velocity or 0.0)))
    return out


def cut_flights(template: Template, k: int) -> Template:
    """``template`` with every flight (no foot down) longer than ``k`` columns cut to ``k``, all feet
    down for the rest, a pronk's too (``schedule.limit_flights``; SayTap rows, the cut is per column)."""
    from saytap_eval.sim.controllers.mpc.schedule import limit_flights

    return Template(limit_flights(template.pattern, k, pronks=True), template.velocity)


def trace(policy, templates: list[Template], seconds: float = 10.0, seed: int = 0, params=None) -> dict:
    """Per template: the fall step (-1: none), the trunk's height and its tilt (deg) per step,
    from the closed loop's own rollout (``sim.rollout.rollout``, nominal dynamics); ``policy`` None
    is the reference (``controllers.mpc.rollout``, the same initial states and raw dict) at
    ``params`` (``MPCParams``; None: its defaults)."""
    if policy is None:
        from saytap_eval.sim.controllers.mpc.rollout import rollout as mpc_rollout

        raw = mpc_rollout(templates, seconds, seed, params=params)
    else:
        from saytap_eval.sim.rollout import rollout

        raw = rollout(templates, policy, seconds, seed)
    fell = np.where(raw["status"] != "ok", raw["steps"] - 1, -1)
    return {"fell": fell, "z": raw["pos"][..., 2], "tilt": raw["tilt"]}


def rows(label_templates, name: str, t: dict, before: int) -> list[str]:
    out = []
    for i, (label, _) in enumerate(label_templates):
        k = int(t["fell"][i])
        ahead = f"{t['tilt'][i, max(0, k - before)]:.0f}" if k >= 0 else "-"
        out.append(f"| {label} | {name} | {k if k >= 0 else '-'} | {np.nanmin(t['z'][i]):.3f} | "
                   f"{np.nanmax(t['tilt'][i]):.0f} | {ahead} |")
    return out


def count_line(name: str, cases, t: dict) -> str:
    """``name``'s falls on the list, with the trials it fell on."""
    fell = [label for (label, _), k in zip(cases, t["fell"]) if k >= 0]
    return f"- {name}: {len(fell)} of {len(cases)} fall" + (f" ({'; '.join(fell)})" if fell else "")


def distinct(cases) -> list[tuple[str, Template]]:
    """The list's distinct templates (rows and velocity), each labelled with its trials, in order."""
    by: dict[Template, list[str]] = {}  # a Template hashes by its pattern and velocity
    for label, t in cases:
        by.setdefault(t, []).append(label)
    return [("; ".join(labels), t) for t, labels in by.items()]


def seed_falls(policy, templates: list[Template], seeds: int, params=None, walk=None, seed0=None) -> np.ndarray:
    """(templates,) how many of the initial-state seeds 0..seeds-1 each template falls under with
    ``policy`` (None: the reference at ``params``); ``walk`` is :func:`trace` (a test's fake).

    ``seed0``, the templates' fall steps under seed 0 from a walk already made (the list's own trace:
    a template's initial state depends on its seed and pattern, not on the batch it walks in), spares
    walking seed 0 again."""
    walk = walk or trace
    first = np.asarray(seed0) if seed0 is not None else walk(policy, templates, seed=0, params=params)["fell"]
    n = (first >= 0).astype(int)
    for seed in range(1, seeds):
        n = n + (walk(policy, templates, seed=seed, params=params)["fell"] >= 0)
    return n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path, help="replay run folders (bench/replay_controllers.py --out's)")
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=POLICY_PT")
    ap.add_argument("--reference", action="store_true",
                    help="also walk them with the reference (mpc), as the controller named mpc")
    ap.add_argument("--reference-falls", action="store_true",
                    help="also list the accepted trials the reference fell on (a replay run with --reference)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=FIELD=VALUE[,FIELD=VALUE...]",
                    help="also walk them with the reference at these MPCParams, as the controller NAME (repeatable)")
    ap.add_argument("--base", default="reference", choices=BASES,
                    help="the params a --set changes: the reference's defaults or the distillation teacher's")
    ap.add_argument("--flight-cap", action="append", type=int, default=[], metavar="K",
                    help="also walk the templates with flights cut to K columns (repeatable)")
    ap.add_argument("--before", type=int, default=15, help="the tilt this many steps before the fall (default 15: 0.3 s)")
    ap.add_argument("--seeds", type=int, default=0, metavar="N",
                    help="also walk each distinct template under the initial-state seeds 0..N-1 and count the "
                         "seeds each controller falls under (default 0: not)")
    a = ap.parse_args(argv)
    policies = named_policies(a.policy, ap.error)
    try:
        settings = build_settings(a.set, a.base) if a.set else []
    except ValueError as exc:
        ap.error(f"--set: {exc}")
    if not (policies or a.reference or settings):
        ap.error("nothing to walk: give --policy, --reference or --set")
    for f in a.folders:
        if not is_run_folder(f):
            ap.error(f"{f}: not a run folder")
    if any(k < 1 for k in a.flight_cap):
        ap.error("--flight-cap K: K is at least 1 column")
    if not 0 <= a.seeds <= 1000:
        ap.error(f"--seeds {a.seeds}: must be in [0, 1000]")
    trials = executed(a.folders)
    if a.reference_falls and not any((r.extra or {}).get("reference") for _, r in trials):
        ap.error("--reference-falls: these folders hold no walk of the reference (run without --no-reference)")
    cases = fallen_accepted(trials, a.reference_falls)
    if not cases:
        print("no accepted trial fell in these folders")
        return 0
    from saytap_eval.sim.controllers.policy import MLPPolicy

    print(f"{len(cases)} accepted trials fell; walked again 10 s, nominal, seed 0\n")
    for name, _, fields in settings:
        print(f"- {name}: {fields or 'the defaults'} over the {a.base}'s params")
    print(f"| trial | controller | fall step | lowest trunk (m) | largest tilt (deg) | tilt {a.before} steps before |")
    print("|---|---|---|---|---|---|")
    counts, caps, seed0 = [], [], {}
    controllers = [(name, MLPPolicy(path), None) for name, path in policies.items()]
    if a.reference:
        controllers.append(("mpc", None, None))  # trace's reference at its defaults
    controllers += [(name, None, params) for name, params, _ in settings]
    for name, policy, params in controllers:
        t = seed0[name] = trace(policy, [c for _, c in cases], params=params)
        print("\n".join(rows(cases, name, t, a.before)), flush=True)
        counts.append(count_line(name, cases, t))
        for k in a.flight_cap:
            t = trace(policy, [cut_flights(c, k) for _, c in cases], params=params)
            caps.append(count_line(f"{name}, flights cut to {k} columns", cases, t))
    print("\n".join(["", *counts, *caps]))
    if a.seeds:
        once = distinct(cases)
        first = [next(i for i, (_, c) in enumerate(cases) if c == t) for _, t in once]  # each one's first trial
        print(f"\nEach distinct template under the initial-state seeds 0-{a.seeds - 1} (10 s, nominal):\n")
        print("| template (its trials) | controller | falls under seeds |\n|---|---|---|")
        for name, policy, params in controllers:
            n = seed_falls(policy, [t for _, t in once], a.seeds, params, seed0=seed0[name]["fell"][first])
            print("\n".join(f"| {' '.join(t.rows())} at {t.velocity:g} m/s ({label}) | {name} | {k} of {a.seeds} |"
                            for (label, t), k in zip(once, n)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
