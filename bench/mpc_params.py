"""What the reference MPC walks of one suite family under other settings (issue 20's teacher).

The students' worst family is BOUND, and the teacher itself falls on the slow ones (T 30, duty
0.4: 9 of 10 nominal runs on its card). This runs the reference (``sim/controllers/mpc``) on the
``wide`` suite's templates of one family (``--suite paper``: the paper suite's; their cycle
lengths, duties and velocities; the same initial states as the card's, seed by seed) once per
setting, and prints per setting the falls and the runs meeting the goals (the card's rule:
agreement >= 0.9, |vx error| <= 0.1 m/s, no fall), in all and per cycle length, with the falls
as a ratio of the first setting's.

A setting is ``NAME=FIELD=VALUE[,FIELD=VALUE...]`` over ``MPCParams`` (``srb.`` and ``swing.``
prefixes reach its parts); ``NAME=`` alone is the defaults: the reference's, or with ``--base
teacher`` the distillation teacher's (``TeacherSettings().params()``: the position held only on
stands, the heading not held, as the students' labels are made). Each row also has the runs' mean
contact agreement and swing recall (a pronk that lands early loses swing cells). Usage::

    python bench/mpc_params.py --family BOUND --T 26,30 --set base= --set h24=srb.horizon=24 \\
        --set nl60=narrow_long=0.6 [--seeds 2] [--dynamics nominal] [--base teacher]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import NAME  # noqa: E402  (the bench scripts' one rule for a name)


def parse_setting(text: str) -> tuple[str, dict]:
    """``NAME=FIELD=VALUE,...`` as (name, {field: value}); ValueError on a malformed one."""
    from saytap_eval.sim.controllers.mpc.params import parse_fields

    name, eq, rest = text.partition("=")
    if not eq or not NAME.fullmatch(name):
        raise ValueError(f"--set {text!r}: expected NAME=FIELD=VALUE[,FIELD=VALUE] (or NAME= for the defaults)")
    try:
        return name, parse_fields(filter(None, rest.split(",")))
    except ValueError as exc:
        raise ValueError(f"--set {text!r}: {exc}") from None


BASES = ("reference", "teacher")
"""``--base``: the params a setting's fields go over."""


def params_from(fields: dict, base: str = "reference"):
    """``MPCParams`` with ``fields`` set over the reference's defaults or the teacher's
    (``params.override``: ValueError on an unknown field)."""
    from saytap_eval.sim.controllers.mpc.params import MPCParams, override
    from saytap_eval.sim.train.teacher import TeacherSettings

    return override(TeacherSettings().params() if base == "teacher" else MPCParams(), fields)


def build_settings(texts: list[str], base: str = "reference") -> list[tuple[str, object, dict]]:
    """``--set`` values as (name, ``MPCParams``, fields), the defaults alone when there are none;
    ValueError on a malformed setting or an unknown field."""
    return [(name, params_from(fields, base), fields)
            for name, fields in (parse_setting(t) for t in (texts or ["defaults="]))]


def falls_ratio(falls: int, first_falls: int | None) -> str:
    """Falls as a ratio of the first setting's ("-" for the first, or when it had none)."""
    return "-" if not first_falls else f"{falls / first_falls:.2f}"


def legend(built) -> str:
    """One line per setting: its name and the fields it changes."""
    return "\n".join(f"- {name}: {fields or 'the defaults'}" for name, _, fields in built)


def drawn(family: str, n: int, seed: int) -> list:
    """``n`` templates of ``family`` as the training draws them (``patterns.sample``, the ``wide``
    ranges; a suite is a grid and misses, e.g., the bounds with a suspension phase), as seed-0 cases."""
    import numpy as np

    from saytap_eval.sim import patterns
    from saytap_eval.sim.benchmark.suites import Case

    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        t = patterns.sample(family, rng)
        out.append(Case(family, f"draw {k}", t.T, round(float(t.pattern.mean()), 3), t, 0))
    return out


def measure(family: str, cycle_lengths: list[int], seeds: int, seconds: float, dynamics: str, params,
            suite: str = "wide", draws: int = 0, draw_seed: int = 0) -> list[dict]:
    """One row per (case, seed): T, duty, velocity, fell, goals_met (the card's rule, ``run.goals_met``).

    ``draws`` > 0 takes that many training draws of the family (:func:`drawn`, one seed) instead of the suite's cases.
    """
    import pandas as pd

    from saytap_eval.sim.benchmark.run import goals_met
    from saytap_eval.sim.benchmark.suites import cases
    from saytap_eval.sim.controllers.mpc import MPCReference
    from saytap_eval.sim.rollout import simulate

    pool = drawn(family, draws, draw_seed) if draws else cases(suite, seeds)
    wanted = [c for c in pool if c.family == family and (not cycle_lengths or c.T in cycle_lengths)]
    rows = []
    for seed in range(1 if draws else seeds):  # one batch per seed, as the card runs them; the draws have one
        chosen = [c for c in wanted if c.seed == seed]
        for c, r in zip(chosen, simulate([c.template for c in chosen], MPCReference(params), seconds, seed, dynamics)):
            rows.append({"T": c.T, "duty": c.duty, "velocity": c.velocity, "fell": bool(r.fell),
                         "contact_agreement": r.contact_agreement, "swing_recall": r.swing_recall,
                         "vx_error": r.vx_error})
    if rows:
        met = goals_met(pd.DataFrame(rows))
        rows = [{**r, "goals_met": bool(ok)} for r, ok in zip(rows, met)]
    return rows


def mean_of(rows: list[dict], key: str) -> str:
    """The mean of ``key`` over the rows that have one, to 3 places ("-" where none has: a stand's swing recall)."""
    values = [r[key] for r in rows if r.get(key) is not None]
    return f"{sum(values) / len(values):.3f}" if values else "-"


def summary(name: str, rows: list[dict], first_falls: int | None, seconds_taken: float) -> str:
    falls = sum(r["fell"] for r in rows)
    met = sum(r["goals_met"] for r in rows)
    by_t = ", ".join(f"T {t}: {sum(r['fell'] for r in rows if r['T'] == t)}"
                     for t in sorted({r["T"] for r in rows}))
    return (f"| {name} | {len(rows)} | {met} ({met / max(1, len(rows)):.0%}) | {falls} | "
            f"{falls_ratio(falls, first_falls)} | {mean_of(rows, 'contact_agreement')} | "
            f"{mean_of(rows, 'swing_recall')} | {by_t} | {seconds_taken:.0f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--family", default="BOUND", help="a family of the suite (default BOUND)")
    ap.add_argument("--suite", default="wide", choices=("wide", "paper"), help="the card's suite to take it from")
    ap.add_argument("--T", default="", help="comma-separated cycle lengths of the suite to keep (default: all)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=FIELD=VALUE", help="a setting (repeatable)")
    ap.add_argument("--draws", type=int, default=0, metavar="N",
                    help="N templates drawn as the training draws them instead of the suite's "
                         "(1 seed; duty: the share of down cells)")
    ap.add_argument("--draw-seed", type=int, default=0, help="the draws' random seed")
    ap.add_argument("--base", default="reference", choices=BASES,
                    help="the params the settings change: the reference's defaults or the distillation teacher's")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--dynamics", default="nominal", help="a dynamics preset (saytap-eval simulate --dynamics list)")
    a = ap.parse_args()
    try:
        built = build_settings(a.set, a.base)
        lengths = [int(t) for t in a.T.split(",") if t.strip()]
    except ValueError as exc:
        ap.error(str(exc))
    if a.draws < 0:
        ap.error(f"--draws {a.draws}: a number of templates, 0 for the suite's")
    if a.draws:
        a.seeds = 1
    source = f"{a.draws} training draws (seed {a.draw_seed}) of" if a.draws else a.suite
    print(f"{source} {a.family}, T {a.T or 'all'}, {a.seeds} seed(s) x {a.seconds:g} s, {a.dynamics}, "
          f"over the {a.base}'s params\n")
    print("| setting | runs | goals met | falls | falls x first | agreement | swing recall | falls by T | s |")
    print("|---|---|---|---|---|---|---|---|---|")
    first = None
    for name, params, _fields in built:
        t0 = time.perf_counter()
        rows = measure(a.family, lengths, a.seeds, a.seconds, a.dynamics, params, a.suite, a.draws, a.draw_seed)
        if not rows:
            ap.error(f"no {a.family} case of the {source} has T in {a.T or 'any'}")
        falls = sum(r["fell"] for r in rows)
        print(summary(name, rows, first, time.perf_counter() - t0), flush=True)
        first = falls if first is None else first
    print("\n" + legend(built))


if __name__ == "__main__":
    main()
