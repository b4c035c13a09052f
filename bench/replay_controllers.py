"""Controllers on the same replayed answers: the rule for the default controller (docs/controllers.md) (issue 9).

Runs the replayed experiment (``saytap-eval run --model replay --interface all --answer-format
both``) once per controller, each into its own run folder, and prints, per interface and answer
format, how many checker-accepted templates each controller realizes (the realized pattern passes
the same checker, paper Sec. 4.2) and how many of them fall, with the ratio to the first
controller; in brackets, the same counted once per distinct template (models repeat themselves).
The default changes when a controller realizes at least as many and falls less
(docs/controllers.md, the default controller). The suites (``saytap-eval bench-controller``) measure the controller on
generated templates; this measures it on the templates models actually wrote. A second table pairs
each controller with the first on the distinct templates (realized by both, by one only, McNemar's
exact p), the comparison that does not count a repeated template five times. ``--reference``
adds two: of the accepted trials the reference (mpc) walks, how many each controller walks; and each
controller's falls on accepted trials, split by whether the reference fell on the same trial.

``--seeds 0,1,2`` runs the experiment once per initial-state seed of the closed loop and counts the
sums (a template walked under another initial state is another walk), with one row per seed beside
them.

Usage::

    python bench/replay_controllers.py --out /tmp/replay_ctl --seeds 0,1,2 \\
        --policy paper=policy/paper/policy.pt --policy v3=policy/v3/policy.pt
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import named_policies  # noqa: E402

from saytap_eval.runs.folder import TrialRecord, is_run_folder, read_config, read_trials
from saytap_eval.runs.summary import mcnemar_exact
from saytap_eval.sim.controllers.envelope import kind


class StaleRun(Exception):
    """A reused run folder holds another controller's run, or records older than this script reads."""


def folders(out: Path, name: str, seed: int = 0) -> list[Path]:
    """The replayed experiment's two run folders for controller ``name`` under ``out``: free and
    structured; initial-state seed 0's are ``NAME`` and ``NAME-structured``, seed k's ``NAME-seedk``..."""
    base = name if seed == 0 else f"{name}-seed{seed}"
    return [out / base, out / f"{base}-structured"]


def run(name: str, policy: str, out: Path, seconds: float, reference: bool = False, seed: int = 0) -> list[Path]:
    """The replayed experiment with ``policy`` into ``out/name`` (and its ``-structured`` twin), with
    the closed loop's initial-state seed ``seed`` (``saytap-eval run --sim-seed``).

    A finished pair is reused when it was run with the same weights path, rollout length and seed;
    one run with others raises StaleRun (remove it or use another ``--out``).
    """
    pair = folders(out, name, seed)
    folder = pair[0]
    for f in pair:
        if is_run_folder(f):
            ident = read_config(f).get("identity", {})
            if (ident.get("sim_policy"), ident.get("sim_seconds"), ident.get("sim_seed", 0)) != (policy, seconds, seed):
                raise StaleRun(f"{f} holds a run of {ident.get('sim_policy') or 'the default controller'} "
                               f"({ident.get('sim_seconds')} s, seed {ident.get('sim_seed', 0)}), not {policy} "
                               f"({seconds:g} s, seed {seed}); remove it or use another --out")
    if not all(is_run_folder(f) and (f / "summary.json").exists() for f in pair):
        cmd = [sys.executable, "-m", "saytap_eval", "run", "--interface", "all", "--answer-format", "both",
               "--policy", policy, "--out", str(folder), "--no-report", "--quiet", "--sim-seconds", str(seconds),
               "--sim-seed", str(seed), "--no-clips"] + ([] if reference else ["--no-reference"])
        subprocess.run(cmd, check=True)
    return pair


def _empty() -> dict[str, int]:
    return dict(accepted=0, realized=0, falls_accepted=0, falls=0, distinct=0, distinct_realized=0)


def executed(folders: list[Path]) -> list[tuple[str, TrialRecord]]:
    """(answer format, record) of every executed trial of the runs (a fall is a result); read once."""
    out = []
    for folder in folders:
        fmt = "structured" if folder.name.endswith("-structured") else "free"
        out += [(fmt, r) for r in read_trials(folder) if r.sim and r.sim.get("status") in ("ok", "fell")]
    return out


def walks(trials: list[tuple[str, TrialRecord]]) -> dict[tuple[str, str, str], bool]:
    """(interface, format, template and velocity) -> realized, for each distinct checker-accepted template.

    A model often writes the same template in all five trials, and a template's rollout does not
    depend on its trial, so these are the different walks the trial counts rest on.
    """
    return {(r.interface, fmt, json.dumps([r.template, r.velocity])): r.sim.get("realized_verdict") == "correct"
            for fmt, r in trials if r.verdict == "correct"}


def tally(trials: list[tuple[str, TrialRecord]]) -> dict[tuple[str, str], dict[str, int]]:
    """(interface, format) -> counts over the executed trials: accepted, realized, falls_accepted,
    falls, and the accepted and realized ones counted once per distinct template (``walks``)."""
    out: dict[tuple[str, str], dict[str, int]] = {}
    for fmt, r in trials:
        c = out.setdefault((r.interface, fmt), _empty())
        accepted = r.verdict == "correct"
        c["accepted"] += accepted
        c["realized"] += accepted and r.sim.get("realized_verdict") == "correct"
        c["falls"] += bool(r.sim.get("fell"))
        c["falls_accepted"] += accepted and bool(r.sim.get("fell"))
    for (interface, fmt, _), realized in walks(trials).items():
        out[(interface, fmt)]["distinct"] += 1
        out[(interface, fmt)]["distinct_realized"] += realized
    return out


def reference_walked(trials: list[tuple[str, TrialRecord]]) -> dict[str, int]:
    """Of the accepted trials the reference walked (its realized verdict correct), how many this
    controller walked too; per trial and per distinct template (issue 20's replayed goal)."""
    both = [(fmt, r) for fmt, r in trials if r.verdict == "correct" and (r.extra or {}).get("reference", {})
            .get("realized_verdict") == "correct"]
    mine = [r.sim.get("realized_verdict") == "correct" for _, r in both]
    distinct = {(r.interface, fmt, json.dumps([r.template, r.velocity])): ok for (fmt, r), ok in zip(both, mine)}
    return dict(trials=len(both), walked=sum(mine), distinct=len(distinct), distinct_walked=sum(distinct.values()))


def reference_falls(trials: list[tuple[str, TrialRecord]]) -> dict[str, int]:
    """This controller's falls on accepted trials, split by what the reference did on the same trial:
    fell too (a template beyond the reference's model and force limits, which a controller that
    does not follow it closely may still survive) or stayed up (a fall of the controller's own).
    Trials without the reference's verdict count under ``unknown``. ``reference_falls``: the
    accepted trials the reference fell on, of which this controller realized ``realized_there``."""
    out = dict(falls=0, reference_fell=0, reference_up=0, unknown=0, reference_falls=0, realized_there=0)
    for _, r in trials:
        if r.verdict != "correct":
            continue
        ref = (r.extra or {}).get("reference")
        if ref and ref.get("fell"):
            out["reference_falls"] += 1
            out["realized_there"] += r.sim.get("realized_verdict") == "correct"
        if r.sim.get("fell"):
            out["falls"] += 1
            out["unknown" if not ref else "reference_fell" if ref.get("fell") else "reference_up"] += 1
    return out


def declines(trials: list[tuple[str, TrialRecord]]) -> dict:
    """Trials a controller stood on by its envelope (``sim.declined``, controllers/envelope.py): all, accepted,
    accepted ones the reference walks, and the accepted ones per declined cell.

    A declined trial whose record does not say its ground (written before ``sim.declined_ground``)
    raises StaleRun: a novelty reason holds its distance and could not be counted by kind.
    """
    out = dict(all=0, accepted=0, reference_walks=0, cells={})
    for fmt, r in trials:
        cell = r.sim.get("declined")
        if not cell:
            continue
        if "declined_ground" not in r.sim:
            raise StaleRun(f"a declined trial ({r.interface} {r.command}/{r.trial}, {fmt}) was recorded before "
                           "sim.declined_ground (a decline's ground); remove its run folders under --out to run them again")
        out["all"] += 1
        if r.verdict == "correct":
            out["accepted"] += 1
            out["reference_walks"] += (r.extra or {}).get("reference", {}).get("realized_verdict") == "correct"
            key = kind(cell, r.sim["declined_ground"])  # a novelty reason holds its distance: by cell and ground
            out["cells"][key] = out["cells"].get(key, 0) + 1
    return out


def paired(ref: dict, other: dict) -> dict[str, float]:
    """Distinct templates both controllers walked: realized by both, by one only, and McNemar's exact p."""
    keys = ref.keys() & other.keys()
    only_ref = sum(ref[k] and not other[k] for k in keys)
    only_other = sum(other[k] and not ref[k] for k in keys)
    return dict(templates=len(keys), both=sum(ref[k] and other[k] for k in keys), only_ref=only_ref,
                only_other=only_other, p=mcnemar_exact(only_ref, only_other))


def markdown(tallies: dict[str, dict]) -> str:
    """One row per interface and format, a column group per controller, ratios to the first."""
    names = list(tallies)
    keys = sorted({k for t in tallies.values() for k in t})
    head = ["interface", "format", "accepted (distinct)"] + [f"{n} realized (distinct)" for n in names] + \
        [f"{n} x {names[0]}" for n in names[1:]] + [f"{n} falls (accepted / all)" for n in names]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key in keys + [("all", "both")]:
        rows = ({n: totals(tallies[n]) for n in names} if key == ("all", "both")
                else {n: tallies[n].get(key, _empty()) for n in names})
        base = rows[names[0]]["realized"]
        ratios = [f"{rows[n]['realized'] / base:.2f}" if base else "-" for n in names[1:]]
        ref = rows[names[0]]
        cells = [key[0], key[1], f"{ref['accepted']} ({ref['distinct']})"] + \
            [f"{rows[n]['realized']} ({rows[n]['distinct_realized']})" for n in names] + \
            ratios + [f"{rows[n]['falls_accepted']} / {rows[n]['falls']}" for n in names]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def totals(tally_: dict[tuple[str, str], dict[str, int]]) -> dict[str, int]:
    """A controller's counts summed over interfaces and formats."""
    out = _empty()
    for counts in tally_.values():
        for k, v in counts.items():
            out[k] += v
    return out


def rule(first: dict[str, int], other: dict[str, int]) -> tuple[bool, list[str]]:
    """The default's rule (docs/controllers.md) for ``other`` against the current default ``first``, on
    their ``totals``: at least as many accepted trials realized, per trial and per distinct template,
    and fewer falls, on the accepted trials and on all executed ones. Returns (met, one line per count)."""
    checks = [("realized, accepted trials", other["realized"], first["realized"], ">="),
              ("realized, distinct templates", other["distinct_realized"], first["distinct_realized"], ">="),
              ("falls, accepted trials", other["falls_accepted"], first["falls_accepted"], "<"),
              ("falls, all executed", other["falls"], first["falls"], "<")]
    lines, met = [], True
    for what, mine, theirs, op in checks:
        ok = mine >= theirs if op == ">=" else mine < theirs
        met &= ok
        lines.append(f"{what}: {mine} {op} {theirs}? {'yes' if ok else 'no'}")
    return met, lines


def paired_markdown(ref: str, by_name: dict[str, dict]) -> str:
    """One row per other controller: templates realized by both, by the reference only, by it only, p."""
    lines = ["| controller | templates | both | only " + ref + " | only this | McNemar exact p |", "|---|---|---|---|---|---|"]
    for name, w in by_name.items():
        if name != ref:
            r = paired(by_name[ref], w)
            lines.append(f"| {name} | {r['templates']} | {r['both']} | {r['only_ref']} | {r['only_other']} | {r['p']:.3f} |")
    return "\n".join(lines)


def summed(counts: list[dict]) -> dict:
    """Count dicts (``tally``'s, ``declines``', ``reference_walked``'s...) added key by key, nested
    dicts too: one controller's counts over several initial-state seeds."""
    out: dict = {}
    for c in counts:
        for k, v in c.items():
            out[k] = summed([out.get(k, {}), v]) if isinstance(v, dict) else out.get(k, 0) + v
    return out


def seeded_walks(per_seed: dict[int, list]) -> dict[tuple, bool]:
    """``walks`` over several seeds: a template walked under another initial state is another walk."""
    return {(seed,) + key: ok for seed, t in per_seed.items() for key, ok in walks(t).items()}


def parse_seeds(text: str, error) -> list[int]:
    """``--seeds 0,1,2`` as distinct non-negative ints, in order; ``error`` reports a bad list and exits."""
    try:
        seeds = [int(x) for x in text.split(",")]
    except ValueError:
        error(f"--seeds {text!r}: expected comma-separated whole numbers such as 0,1,2")
    if any(x < 0 for x in seeds) or len(set(seeds)) != len(seeds):
        error(f"--seeds {text!r}: seeds are distinct and not negative")
    return seeds


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python bench/replay_controllers.py", description=__doc__.split("\n")[0])
    ap.add_argument("--policy", action="append", required=True, metavar="NAME=POLICY_PT",
                    help="a controller to compare (repeat; the first is the reference)")
    ap.add_argument("--out", required=True, help="one run folder per controller goes here (reused when complete)")
    ap.add_argument("--sim-seconds", type=float, default=10.0)
    ap.add_argument("--seeds", default="0", metavar="0,1,2",
                    help="the closed loop's initial-state seeds (saytap-eval run --sim-seed): one replayed experiment "
                    "per seed and controller; the tables and the rule count their sums (default 0)")
    ap.add_argument("--reference", action="store_true",
                    help="also walk the accepted templates with the reference (mpc) and count, per controller, the "
                    "ones it walks of those the reference walks")
    args = ap.parse_args(argv)
    pairs = named_policies(args.policy, ap.error)
    seeds = parse_seeds(args.seeds, ap.error)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:  # name -> seed -> executed trials
        runs = {name: {seed: executed(run(name, path, out, args.sim_seconds, args.reference, seed)) for seed in seeds}
                for name, path in pairs.items()}
        dec = {name: summed([declines(t) for t in by_seed.values()]) for name, by_seed in runs.items()}
    except StaleRun as exc:
        ap.error(str(exc))
    each = {name: {seed: tally(t) for seed, t in by_seed.items()} for name, by_seed in runs.items()}
    tallies = {name: summed(list(by_seed.values())) for name, by_seed in each.items()}
    if len(seeds) > 1:
        print(f"Summed over the initial-state seeds {', '.join(map(str, seeds))} (a template is counted once per seed):\n")
    print(markdown(tallies))
    ref = next(iter(runs))
    print(f"\nThe default's rule against {ref} (docs/controllers.md, the default controller):\n")
    for name in list(tallies)[1:]:
        met, lines = rule(totals(tallies[ref]), totals(tallies[name]))
        print(f"- {name}: {'met' if met else 'not met'} ({'; '.join(lines)})")
    if len(seeds) > 1:
        print("\nPer seed:\n")
        print("| controller | seed | realized (distinct) | falls (accepted / all) | the rule against " + ref + " |"
              "\n|---|---|---|---|---|")
        for name, by_seed in each.items():
            for seed, t in by_seed.items():
                mine, theirs = totals(t), totals(each[ref][seed])
                verdict = "-" if name == ref else "met" if rule(theirs, mine)[0] else "not met"
                print(f"| {name} | {seed} | {mine['realized']} ({mine['distinct_realized']}) | "
                      f"{mine['falls_accepted']} / {mine['falls']} | {verdict} |")
    print(f"\nPaired on distinct templates, against {ref}:\n")
    print(paired_markdown(ref, {name: seeded_walks(by_seed) for name, by_seed in runs.items()}))
    if any(d["all"] for d in dec.values()):
        print("\nStood on by the controller's envelope (declined: neither realized nor fallen):\n")
        print("| controller | declined (accepted / all) | accepted the reference walks | accepted, by cell |\n|---|---|---|---|")
        for name, d in dec.items():
            cells = "; ".join(f"{c}: {k}" for c, k in sorted(d["cells"].items())) or "-"
            walked = d["reference_walks"] if args.reference else "-"  # no reference walked: nothing to count
            print(f"| {name} | {d['accepted']} / {d['all']} | {walked} | {cells} |")
    if args.reference:
        print("\nOf the accepted templates the reference (mpc) walks, the ones each controller walks:\n")
        print("| controller | trials | walked | share | distinct | walked | share |\n|---|---|---|---|---|---|---|")
        for name, by_seed in runs.items():
            w = summed([reference_walked(t) for t in by_seed.values()])
            share = lambda a, b: f"{a / b:.0%}" if b else "-"  # noqa: E731
            print(f"| {name} | {w['trials']} | {w['walked']} | {share(w['walked'], w['trials'])} | {w['distinct']} | "
                  f"{w['distinct_walked']} | {share(w['distinct_walked'], w['distinct'])} |")
        print("\nFalls on accepted trials, by what the reference did on the same trial:\n")
        print("| controller | falls | the reference fell too | the reference stayed up | realized where the reference fell |"
              "\n|---|---|---|---|---|")
        for name, by_seed in runs.items():
            f = summed([reference_falls(t) for t in by_seed.values()])
            unknown = f" (no reference verdict: {f['unknown']})" if f["unknown"] else ""
            print(f"| {name} | {f['falls']}{unknown} | {f['reference_fell']} | {f['reference_up']} | "
                  f"{f['realized_there']} of {f['reference_falls']} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
