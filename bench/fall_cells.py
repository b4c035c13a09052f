"""Where controllers fall on the training draws, by what a template shows (issue 20).

Every moving ``wide`` family is drawn ``--draws`` times as the training draws it
(``patterns.sample``, one rng over the families in order, as ``teacher_declines.py`` draws them).
Each ``--policy`` walks all of them at once on the nominal robot (``sim.rollout.rollout``,
``--seconds``, seed 0); ``--teacher`` adds the distillation teacher, alone, for its 8 s episode (as
``teacher_declines.py``: the slow part, about 15 min for 120 draws per family on two cores). The
falls are counted per cell of what a controller can see in a template (``controllers/envelope.py``'s
``cell``): the commanded speed band, whether the cycle has a flight (a column with no foot down), its
shape (``pronk``: the four feet in step; ``3legs``: one foot never down; ``2legs``: two or more;
``other``; envelope schema 2: before it, ``3legs`` held two or more too, which no training draw has).

``--replay NAME=DIR`` applies a decline rule to a policy's stored replayed experiment
(``bench/replay_controllers.py --out DIR``: DIR/NAME and DIR/NAME-structured): every accepted trial
whose cell the policy fell on in at least ``--decline-above`` of its training draws is counted as
declined (the robot would stand: not realized, not a fall; one table per share given). The rule is
read from the training draws only; the replay's counts with and without it are printed beside each
other. ``--card NAME=DIR`` does the same on a policy's card (DIR/benchmark.csv, the rows of
``python -m saytap_eval.sim.benchmark.card DIR``): the wide suite's runs whose template is in a
declined cell count as standing (the goals not met, no fall), per dynamics preset.

Usage::

    python bench/fall_cells.py --policy NAME=POLICY_PT [...] [--teacher [distill's --teacher-* options]]
        [--draws 120] [--draw-seed 11] [--seconds 10] [--replay NAME=DIR ...] [--card NAME=DIR ...]
        [--decline-above 0.25 ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import add_teacher_options, named_policies, teacher_settings  # noqa: E402

from saytap_eval.language.template import Template  # noqa: E402

# the envelope's cells and draws (controllers/envelope.py, benchmark/envelope.py): one definition
from saytap_eval.sim.benchmark.envelope import cell_falls  # noqa: E402
from saytap_eval.sim.benchmark.envelope import training_draws as draws  # noqa: E402
from saytap_eval.sim.controllers.envelope import cell  # noqa: E402


def declined_cells(falls: dict[tuple, tuple[int, int]], above: float) -> set[tuple]:
    """The cells a controller fell on in at least ``above`` of their draws."""
    return {c for c, (f, n) in falls.items() if n and f / n >= above}


def replay_counts(trials, declined: set[tuple]) -> dict[str, int]:
    """Accepted trials, realized and falls, and the same with the ``declined`` cells standing instead."""
    acc = [r for _, r in trials if r.verdict == "correct"]
    kept = [r for r in acc if cell(Template.from_rows(r.template).pattern, r.velocity) not in declined]

    def real(rs):
        return sum(r.sim.get("realized_verdict") == "correct" for r in rs)

    def fall(rs):
        return sum(r.sim.get("status") == "fell" for r in rs)

    return {"accepted": len(acc), "realized": real(acc), "falls": fall(acc), "declined": len(acc) - len(kept),
            "realized_gated": real(kept), "falls_gated": fall(kept)}


def card_counts(csv: Path, declined: set[tuple]) -> dict[str, dict[str, int]]:
    """Per dynamics preset of a card's wide suite: runs, goals met and falls, and the same with the
    runs of the ``declined`` cells standing instead (the wide templates are the same for every seed)."""
    import pandas as pd

    from saytap_eval.sim.benchmark.suites import wide_cases

    cells = {(c.family, c.name, c.velocity): cell(c.template.pattern, c.velocity) for c in wide_cases(0)}
    rows = pd.read_csv(csv)
    rows = rows[rows["suite"] == "wide"]
    out = {}
    for dyn, g in rows.groupby("dynamics", sort=False):
        met, fell = g["goals_met"].astype(bool), g["fell"].astype(bool)
        dec = [cells[(f, n, float(v))] in declined for f, n, v in zip(g["family"], g["case"], g["velocity"])]
        keep = ~np.array(dec, dtype=bool)
        out[str(dyn)] = {"runs": len(g), "met": int(met.sum()), "falls": int(fell.sum()), "declined": int((~keep).sum()),
                         "met_gated": int(met[keep].sum()), "falls_gated": int(fell[keep].sum())}
    return out


def _name(c: tuple) -> str:
    return f"{c[0]:g} m/s, {'flight' if c[1] else 'no flight'}, {c[2]}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", action="append", default=[], metavar="NAME=POLICY_PT")
    ap.add_argument("--teacher", action="store_true", help="also walk the distillation teacher (slow)")
    ap.add_argument("--draws", type=int, default=120, help="templates per moving family (default 120)")
    ap.add_argument("--draw-seed", type=int, default=11)
    ap.add_argument("--seconds", type=float, default=10.0, help="the policies' horizon (default 10: the replay's)")
    ap.add_argument("--replay", action="append", default=[], metavar="NAME=DIR",
                    help="a --policy NAME's replayed experiment (bench/replay_controllers.py --out DIR)")
    ap.add_argument("--card", action="append", default=[], metavar="NAME=DIR",
                    help="a --policy NAME's card folder (DIR/benchmark.csv)")
    ap.add_argument("--decline-above", type=float, action="append", default=[],
                    help="the decline rule's fall share (repeatable; default 0.25)")
    ap.add_argument("--processes", type=int, default=2, help="the teacher's processes (default 2)")
    add_teacher_options(ap)
    a = ap.parse_args(argv)
    a.decline_above = a.decline_above or [0.25]
    if a.draws < 1 or not 0 < a.seconds <= 600 or a.processes < 1 or not all(0 < x <= 1 for x in a.decline_above):
        ap.error("--draws and --processes are at least 1, --seconds in (0, 600], --decline-above in (0, 1]")
    policies = named_policies(a.policy, ap.error)
    replays = {}
    for text in a.replay:
        name, _, folder = text.partition("=")
        if name not in policies or not (Path(folder) / name).is_dir():
            ap.error(f"--replay {text}: expected NAME=DIR with NAME a --policy and DIR/NAME a replayed run folder")
        replays[name] = Path(folder)
    cards = {}
    for text in a.card:
        name, _, folder = text.partition("=")
        if name not in policies or not (Path(folder) / "benchmark.csv").is_file():
            ap.error(f"--card {text}: expected NAME=DIR with NAME a --policy and DIR/benchmark.csv a card's rows")
        cards[name] = Path(folder) / "benchmark.csv"
    if not policies and not a.teacher:
        ap.error("give at least one --policy NAME=POLICY_PT or --teacher")
    params = teacher_settings(a, ap.error).params() if a.teacher else None
    return run(policies, params, replays, cards, a)


def run(policies: dict[str, str], params, replays: dict[str, Path], cards: dict[str, Path], a) -> int:
    """Walk the draws, print the cells' table and, for ``replays`` and ``cards``, the decline rule's."""
    from saytap_eval.sim.controllers.policy import MLPPolicy
    from saytap_eval.sim.rollout import rollout

    t0 = time.time()
    temps = draws(a.draws, a.draw_seed)
    table: dict[str, dict] = {}
    if params is not None:
        from saytap_eval.sim.a1 import CONTROL_DT
        from saytap_eval.sim.controllers.mpc.rollout import rollout as mpc_rollout
        from saytap_eval.sim.train.distill import default_config

        seconds = default_config().sim.episode_steps * CONTROL_DT  # distill's episode, as teacher_declines.py walks it
        raw = mpc_rollout(temps, seconds, 0, params=params, processes=a.processes)
        table[f"teacher ({seconds:g} s)"] = cell_falls(temps, raw["status"] != "ok")
    for name, path in policies.items():
        policy = MLPPolicy(path, envelope=False)  # its own falls, not an envelope's
        table[name] = cell_falls(temps, rollout(temps, policy, a.seconds, 0)["status"] != "ok")
    print(f"{a.draws} draws of each moving wide family (draw seed {a.draw_seed}), nominal, seed 0; "
          f"policies {a.seconds:g} s: falls / draws per cell\n")
    names = list(table)
    print("| cell | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    cells = list(next(iter(table.values())))
    for c in cells:
        print(f"| {_name(c)} | " + " | ".join(f"{table[n][c][0]} / {table[n][c][1]}" for n in names) + " |")
    print("| all | " + " | ".join(f"{sum(f for f, _ in table[n].values())} / {len(temps)}" for n in names) + " |")
    import replay_controllers

    trials = {name: replay_controllers.executed([f for f in replay_controllers.folders(folder, name) if f.is_dir()])
              for name, folder in replays.items()}
    for above in a.decline_above if replays else []:
        print(f"\nThe replayed experiment, accepted trials, with the cells each policy fell on in >= "
              f"{above:g} of its training draws declined (standing: not realized, no fall)\n")
        print("| policy | declined cells | accepted | realized | falls | declined trials | realized, gated | falls, gated |")
        print("|---|---|---|---|---|---|---|---|")
        for name in replays:
            dec = declined_cells(table[name], above)
            k = replay_counts(trials[name], dec)
            print(f"| {name} | {'; '.join(_name(c) for c in sorted(dec)) or 'none'} | {k['accepted']} | {k['realized']} | "
                  f"{k['falls']} | {k['declined']} | {k['realized_gated']} | {k['falls_gated']} |")
    for above in a.decline_above if cards else []:
        print(f"\nThe card's wide suite, with the cells each policy fell on in >= {above:g} of its training "
              f"draws declined (standing: the goals not met, no fall)\n")
        print("| policy | dynamics | runs | goals met | falls | declined runs | goals met, gated | falls, gated |")
        print("|---|---|---|---|---|---|---|---|")
        for name, csv in cards.items():
            for dyn, k in card_counts(csv, declined_cells(table[name], above)).items():
                print(f"| {name} | {dyn} | {k['runs']} | {k['met']} | {k['falls']} | {k['declined']} | "
                      f"{k['met_gated']} | {k['falls_gated']} |")
    print(f"\n{time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
