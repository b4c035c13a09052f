"""What the reference MPC, the distillation's teacher and learned controllers do with the flight phases models write.

The models' bounds in the replayed answers ask for flights of up to 0.28 s landing on the front pair,
far longer than the wide suite's (at most 0.06 s). This collects, from one or more run folders
(``saytap-eval run`` output, e.g. ``bench/replay_controllers.py``'s), every distinct checker-accepted
template with a flight phase, walks each once per setting with the reference (the run's seconds,
nominal, seed 0, as the experiment's reference walk), and prints per setting the falls (with the
ratio to the first setting's) and the templates realized (the command's own checker accepts the
realized pattern, paper Sec. 4.2), in all and by the template's longest flight (control steps).
``--teacher`` adds the distillation's teacher (distill's ``--teacher-*`` options over its defaults)
and ``--policy`` learned controllers, on the same templates: a student that falls where its
teacher walks has not learned the landing; one whose teacher falls was taught to fall (issue 20).

A setting is ``NAME=FIELD=VALUE[,FIELD=VALUE...]`` over ``MPCParams``, as in ``bench/mpc_params.py``.
Usage::

    python bench/mpc_flights.py /tmp/replay/v4 /tmp/replay/v4-structured \\
        --set off=max_flight=0 --set m4=max_flight=4 --set m8=max_flight=8
    python bench/mpc_flights.py /tmp/replay/v4 --teacher [--teacher-set max_flight=0] \\
        --policy v4=policy/v4/policy.pt
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import add_teacher_options, named_policies, one_thread, teacher_options_given, teacher_settings  # noqa: E402
from mpc_params import build_settings, falls_ratio, legend  # noqa: E402  (the same settings)


def flight_templates(folders: list[Path]) -> tuple[list[tuple[int, object, int]], float]:
    """The distinct accepted (command, ``Template``, longest flight in control steps) with a flight
    phase in ``folders``, and the runs' rollout seconds; ValueError on a folder that is not a run
    folder or runs of other lengths."""
    from saytap_eval.language.template import Template
    from saytap_eval.runs.folder import is_run_folder, read_config, read_trials
    from saytap_eval.sim.controllers.mpc.schedule import Schedule

    found: dict[tuple, tuple[int, object, int] | None] = {}  # None: no flight
    seconds = set()
    for folder in folders:
        if not is_run_folder(folder):
            raise ValueError(f"{folder} is not a run folder (saytap-eval run --out)")
        seconds.add(read_config(folder).get("identity", {}).get("sim_seconds"))
        for r in read_trials(folder):
            if r.verdict != "correct" or not r.sim or not r.template:
                continue
            key = (tuple(r.template), float(r.velocity))
            if key not in found:  # models repeat themselves: each distinct template is scheduled once
                t = Template.from_rows(list(r.template), r.velocity)
                flight = Schedule(t).max_flight
                found[key] = (r.command, t, flight) if flight else None
    if len(seconds) != 1 or None in seconds:
        raise ValueError(f"the run folders' rollouts last {sorted(map(str, seconds))} s: give runs of one length")
    return [v for v in found.values() if v], float(seconds.pop())


def walk(items, controller, seconds: float) -> list[dict]:
    """One row per template walked by ``controller`` (a ``MPCReference``, a teacher, a learned policy):
    its longest flight, fell, realized (its command's checker on the realized pattern)."""
    from saytap_eval.language.realized import realized_fields
    from saytap_eval.sim.rollout import simulate

    results = simulate([t for _, t, _ in items], controller, seconds=seconds, seed=0, dynamics="nominal")
    rows = []
    for (command, t, flight), r in zip(items, results):
        real = realized_fields(command, r.realized, r.vx, t.T, r.fell, r.steps)
        rows.append({"flight": flight, "fell": bool(r.fell),
                     "realized": real["realized_verdict"] == "correct"})
    return rows


def controllers(built, teacher, policies: dict[str, str]):
    """(name, builder) per row: the reference's settings, the teacher (``TeacherSettings`` or None),
    then the learned controllers ({name: policy.pt}); built lazily, so mujoco and torch load late."""
    from saytap_eval.sim.controllers.mpc import MPCReference
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.train.distill import default_config

    rows = [(name, lambda p=params: MPCReference(p)) for name, params, _ in built]
    if teacher is not None:
        rows.append(("teacher", lambda: teacher.build(default_config().sim.obs)))
    rows += [(name, lambda p=path: MLPPolicy(p)) for name, path in policies.items()]
    return rows


def summary(name: str, rows: list[dict], first_falls: int | None, seconds_taken: float) -> str:
    falls, real = sum(r["fell"] for r in rows), sum(r["realized"] for r in rows)
    by = ", ".join(f"{f}: {sum(r['fell'] for r in rows if r['flight'] == f)}/{sum(r['flight'] == f for r in rows)}"
                   for f in sorted({r["flight"] for r in rows}))
    return f"| {name} | {len(rows)} | {falls} | {falls_ratio(falls, first_falls)} | {real} | {by} | {seconds_taken:.0f} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="run folders whose accepted templates to walk")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=FIELD=VALUE",
                    help="a setting of the reference (repeatable; none: its defaults)")
    ap.add_argument("--teacher", action="store_true", help="also walk the distillation's teacher (options below)")
    add_teacher_options(ap)
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=POLICY_PT",
                    help="also walk this learned controller (repeatable)")
    a = ap.parse_args()
    policies = named_policies(a.policy, ap.error)
    if teacher_options_given(ap, a) and not a.teacher:
        ap.error("the --teacher-* options set the teacher's row: give --teacher too")
    teacher = teacher_settings(a, ap.error) if a.teacher else None
    try:
        built = build_settings(a.set)
        items, seconds = flight_templates(a.runs)
    except ValueError as exc:
        ap.error(str(exc))
    if not items:
        ap.error("no accepted template with a flight phase in those runs")
    print(f"{len(items)} distinct accepted templates with a flight, {seconds:g} s each, nominal, seed 0\n")
    print("| setting | templates | falls | falls x first | realized | falls by longest flight (steps) | s |")
    print("|---|---|---|---|---|---|---|")
    first = None
    for name, make in controllers(built, teacher, policies):
        t0 = time.perf_counter()
        with one_thread():
            rows = walk(items, make(), seconds)
        print(summary(name, rows, first, time.perf_counter() - t0), flush=True)
        first = sum(r["fell"] for r in rows) if first is None else first
    print("\n" + legend(built))
    if teacher is not None:
        print(f"- teacher: fit {teacher.fit}, MPCParams changes {list(teacher.fields)}")


if __name__ == "__main__":
    main()
