"""The distillation's teacher on a card's suite: how good are the labels' controller's walks? (issue 20)

The teacher (``sim/train/teacher.py``: the reference MPC acting through the servos with one target
per control step, as a student does) walks the card's cases of one suite (``wide``, or ``paper``:
the training generator's, about a third of the students' training templates) and seed for 10 s, with
distill's default teacher settings and the options below; it prints the goals met, the falls and
the mean contact agreement per family, beside the reference's and a student's rows from their
``benchmark.csv`` (the same cases and seed) when given. A student imitates this controller, so a
case it falls on is one whose labels teach falling.

Usage::

    python bench/teacher_suite.py [--no-teacher-fit] [--teacher-set FIELD=VALUE] [distill's other --teacher-* options]
        [--suite wide|paper] [--family BOUND] [--min-T 26]
        [--dynamics nominal] [--seed 0] [--compare NAME=BENCHMARK_CSV] [--csv PATH]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import add_teacher_options, named_files, one_thread, teacher_settings  # noqa: E402


def teacher_rows(teacher, suite: str, family: str | None, min_t: int, dynamics: str, seed: int) -> pd.DataFrame:
    """One row per ``suite`` case of ``seed`` (of ``family``, T >= ``min_t``) walked by ``teacher`` (``TeacherSettings``)."""
    from saytap_eval.sim.benchmark.run import goals_met
    from saytap_eval.sim.benchmark.suites import cases
    from saytap_eval.sim.rollout import simulate
    from saytap_eval.sim.train.distill import default_config

    chosen = [c for c in cases(suite, seed + 1) if c.seed == seed and (family is None or c.family == family)
              and c.T >= min_t]
    policy = teacher.build(default_config().sim.obs)
    results = simulate([c.template for c in chosen], policy, seconds=10.0, seed=seed, dynamics=dynamics)
    df = pd.DataFrame([{"family": c.family, "case": c.name, "velocity": c.velocity, **r.as_dict()}
                       for c, r in zip(chosen, results)])
    df["met"] = goals_met(df)
    return df


def stored_rows(path: Path, like: pd.DataFrame, suite: str, dynamics: str, seed: int) -> pd.DataFrame:
    """A card's rows (``benchmark.csv``) for the same cases of ``suite``, in the same order, or ValueError."""
    df = pd.read_csv(path)
    df = df[(df.suite == suite) & (df.dynamics == dynamics) & (df.seed == seed)].reset_index(drop=True)
    keys = list(zip(like.case, like.velocity))
    by = {}
    for i, k in enumerate(zip(df.case, df.velocity)):
        by.setdefault(k, []).append(i)
    taken = []
    for k in keys:  # a case name with a velocity repeats (shifts): take them in order
        if not by.get(k):
            raise ValueError(f"{path}: no {suite} row for {k[0]} at {k[1]} m/s (seed {seed}, {dynamics})")
        taken.append(by[k].pop(0))
    out = df.iloc[taken].reset_index(drop=True)
    out["met"] = out["goals_met"].astype(bool) if "goals_met" in out else False
    return out


def table(frames: dict[str, pd.DataFrame]) -> str:
    """Markdown: per family, each controller's goals met, falls / runs and mean agreement."""
    names = list(frames)
    head = "| family | runs | " + " | ".join(f"{n}: met / falls / agreement" for n in names) + " |"
    lines = [head, "|---|---|" + "---|" * len(names)]
    first = frames[names[0]]
    groups = [*sorted(first.family.unique()), "all"]
    for fam in groups:
        cells = []
        for n in names:
            f = frames[n] if fam == "all" else frames[n][first.family.values == fam]
            cells.append(f"{f.met.mean():.0%} / {int(f.fell.astype(bool).sum())} / {f.contact_agreement.mean():.3f}")
        n_runs = len(first) if fam == "all" else int((first.family == fam).sum())
        lines.append(f"| {fam} | {n_runs} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_teacher_options(ap)
    ap.add_argument("--suite", choices=("wide", "paper"), default="wide", help="the card's suite (default wide)")
    ap.add_argument("--family", default=None, help="only this family of the suite (e.g. BOUND)")
    ap.add_argument("--min-T", type=int, default=0, help="only cases of at least this cycle length")
    ap.add_argument("--dynamics", default="nominal")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--csv", default=None, metavar="PATH", help="also write the teacher's rows (one per run) here")
    ap.add_argument("--compare", action="append", default=[], metavar="NAME=BENCHMARK_CSV",
                    help="a card's benchmark.csv whose rows for the same cases are shown beside (repeatable)")
    a = ap.parse_args()
    others = {n: Path(p) for n, p in named_files(a.compare, ap.error, "--compare", "BENCHMARK_CSV").items()}
    teacher = teacher_settings(a, ap.error)
    with one_thread():
        frames = {"teacher": teacher_rows(teacher, a.suite, a.family, a.min_T, a.dynamics, a.seed)}
    if a.csv:
        frames["teacher"].to_csv(a.csv, index=False)
    try:
        frames.update({n: stored_rows(p, frames["teacher"], a.suite, a.dynamics, a.seed) for n, p in others.items()})
    except ValueError as exc:
        ap.error(str(exc))
    print(f"teacher: fit {teacher.fit}, MPCParams changes {list(teacher.fields)}; {a.suite} seed {a.seed}, "
          f"{a.dynamics}, 10 s\n")
    print(table(frames))


if __name__ == "__main__":
    main()
