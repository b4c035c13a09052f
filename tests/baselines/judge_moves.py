"""Which trials changed verdict between two runs of the same recordings (judge v2 -> v3, issue 21).

    .venv/bin/python tests/baselines/judge_moves.py BEFORE AFTER [AFTER_TEMPLATES]

BEFORE and AFTER are run folders of ``saytap-eval run --interface all --answer-format both --out X``
(that command writes X and X-structured; pass X, the -structured folder is read beside it). Prints
Markdown: the accuracies side by side (template and realized, per interface and answer format), the
template-level moves trial by trial, and the realized-level moves counted by the rule that moved them.
AFTER_TEMPLATES (optional; a ``--no-sim`` run pair of the same shape) gives the template-level
verdicts and reasons instead of AFTER, when the judge's wording changed after the closed-loop run.
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

# (substring of a reason, the rule it names); the first match wins
RULES = [
    ("do not land together", "pair not together: touchdowns more than tau apart"),
    ("do not lift off together", "pair not together: lift-offs more than tau apart"),
    ("do not move together", "pair not together: different step counts"),
    ("Hz", "step frequency outside 1.5-5 Hz"),
    ("lies inside", "one pair's stance nested in the other's"),
    ("pairs land together", "pairs land within tau of each other"),
    ("pairs lift off together", "pairs lift off within tau of each other"),
    ("do not take turns", "pairs do not take turns"),
    ("should alternate with the", "command 22: RL does not alternate with FL-RR as in a trot"),
    ("follows the", "alternation offset outside the gait's range"),
    ("no suspension phase of at least", "command 21: no suspension phase of 2 steps"),
    ("suspension phase of at least", "bound: suspension under 25%"),
    ("lift off together", "command 24: legs lift off within tau"),
    ("walking forward", "command 29: limping needs a forward velocity"),
    ("neither a pronk nor a bound", "command 26: neither a pronk nor a bound"),
    ("a pronk at", "command 26: a pronk (v2 took only a bound)"),
    # judge v2's reasons
    ("differ at steps", "v2: pair rows agree at < 90% of the columns"),
    ("agree at", "v2: pairs agree at > 80% of the columns"),
    ("do not alternate", "v2: touchdowns do not interleave"),
    ("steps per cycle differ", "v2: step counts differ"),
    ("land at the same step", "v2: pairs land at the same step"),
    ("fell", "the robot fell"),
    ("velocity", "velocity"),
]


def rule(reason: str | None) -> str:
    for key, name in RULES:
        if reason and key in reason:
            return name
    return (reason or "?")[:60]


def records(folder: Path) -> dict:
    out = {}
    for line in (folder / "responses.jsonl").read_text().splitlines():
        r = json.loads(line)
        fmt = "structured" if r.get("structured") else "free"
        sim = r.get("sim") or {}
        out[(fmt, r["interface"], r["command"], r["trial"])] = {
            "verdict": r.get("verdict"), "reason": r.get("reason"), "template": r.get("template"),
            "realized": sim.get("realized_verdict"), "realized_reason": sim.get("realized_reason")}
    return out


def both(run: Path) -> tuple[dict, dict]:
    recs, summaries = {}, {}
    for fmt, folder in (("free", run), ("structured", run.with_name(run.name + "-structured"))):
        recs.update(records(folder))
        summaries[fmt] = json.loads((folder / "summary.json").read_text())
    return recs, summaries


def fmt(x) -> str:
    return "-" if x is None else f"{x:.3f}"


def main(before: str, after: str, after_templates: str | None = None) -> int:
    old, s_old = both(Path(before))
    new, s_new = both(Path(after))
    tmpl = both(Path(after_templates))[0] if after_templates else new
    print("## Accuracies, judge v2 -> v3\n")
    print("| format | interface | basic | extended | realized basic | realized extended | realized basic, distinct templates |")
    print("|---|---|---|---|---|---|---|")
    for f in ("free", "structured"):
        for iface, e in s_new[f]["interfaces"].items():
            o = s_old[f]["interfaces"][iface]
            cells = [f"{fmt(o[k]['accuracy'])} -> {fmt(e[k]['accuracy'])}" for k in ("basic", "extended")]
            cells += [f"{fmt(o[k].get('realized_accuracy'))} -> {fmt(e[k].get('realized_accuracy'))}"
                      for k in ("basic", "extended")]
            cells.append(f"(v2 had none) {fmt(e['basic'].get('realized_accuracy_distinct'))} of "
                         f"{e['basic'].get('distinct_templates')}")
            print(f"| {f} | {iface} | " + " | ".join(cells) + " |")
    for level, vk, rk in (("template", "verdict", "reason"), ("realized", "realized", "realized_reason")):
        now = tmpl if level == "template" else new
        moved = [(k, old[k], now[k]) for k in sorted(now, key=str) if k in old and old[k][vk] != now[k][vk]]
        up = sum(n[vk] == "correct" for _, _, n in moved)
        print(f"\n## {level.capitalize()}-level moves: {len(moved)} trials ({up} now correct, "
              f"{len(moved) - up} now incorrect)\n")
        counts = Counter()
        for k, o, n in moved:
            why = rule(n[rk]) if n[vk] != "correct" else "was: " + rule(o[rk])
            counts[(k[1], n[vk], why)] += 1
        print("| interface | now | rule (for a trial now correct: the v2 rule it failed) | trials |")
        print("|---|---|---|---|")
        for (iface, now, why), c in sorted(counts.items(), key=lambda x: (x[0][0], x[0][1], -x[1])):
            print(f"| {iface} | {now} | {why} | {c} |")
        if level == "template":
            print("\n| format | interface | command | trial | v2 | v3 | v3 reason (now incorrect) or v2 reason (now correct) |")
            print("|---|---|---|---|---|---|---|")
            for k, o, n in moved:
                why = n[rk] if n[vk] != "correct" else o[rk]
                print(f"| {k[0]} | {k[1]} | {k[2]} | {k[3]} | {o[vk]} | {n[vk]} | {why[:150]} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:4]))
