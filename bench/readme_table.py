"""The README's main results table, printed from run folders (numbers come from a command, never by hand).

    saytap-eval run --interface all --answer-format both --no-clips --out results/readme   # with the reference
    python bench/readme_table.py results/readme results/readme-structured

Each folder is read through ``saytap_eval.runs.folder``; a structured run's rows are labelled so; an
(interface, format) row already printed from an earlier folder is not printed again.
Columns: template accuracy on the 25 basic commands (95% interval clustered by command) beside the
paper's GPT-4 figure; realized accuracy with the default controller and with the reference
controller ``mpc`` (a rejected answer fails for both); the share of accepted trials the reference
walks; pass^5 / pass@5; noanswer; the extended commands; contact agreement over every executed
template with its two chance levels (all feet down; the best constant per foot); kappa; vx error;
falls over executed (accepted) templates.
"""

from __future__ import annotations

import sys
from pathlib import Path

from saytap_eval.language.paper import OVERALL
from saytap_eval.runs.folder import read_config, read_summary


def _f(x, nd: int = 3) -> str:
    return "-" if x is None else f"{x:.{nd}f}"


def _ci(acc, ci) -> str:
    return f"{_f(acc)} [{_f(ci[0])}, {_f(ci[1])}]" if acc is not None else "-"


HEADER = ("| interface | template accuracy | paper (GPT-4) | realized: default | realized: reference | reference walks "
          "(accepted) | pass^5 / pass@5 | noanswer | extended (26-30): template / realized | contact agreement "
          "(chance: all down, best constant) | kappa | mean vx error | falls (accepted) |")


def rows(folder: Path, seen: set | None = None) -> list[str]:
    summary = read_summary(folder)
    structured = bool(read_config(folder).get("identity", {}).get("structured"))
    out = []
    seen = set() if seen is None else seen
    for name, e in summary["interfaces"].items():
        if (name, structured) in seen:
            continue
        seen.add((name, structured))
        b, x = e["basic"], e["extended"]
        cl = e.get("closed_loop") or {}
        allc, acc = cl.get("all", {}), cl.get("accepted", {})
        ref = e.get("reference") or {}
        walks = (f"{_f(ref.get('feasible_share'), 2)} ({ref.get('reference_walks')}/{ref.get('accepted_trials')})"
                 if ref else "-")
        out.append(
            f"| {name}{', structured' if structured else ''} | {_ci(b['accuracy'], b['ci95'])} | "
            f"{OVERALL.get(name, '-')} | {_ci(b.get('realized_accuracy'), b.get('realized_ci95', [None, None]))} | "
            f"{_ci(ref.get('basic', {}).get('realized_accuracy'), ref.get('basic', {}).get('realized_ci95', [None, None]))}"
            f" | {walks} | {_f(b.get('pass_all_k'), 2)} / {_f(b.get('pass_any_k'), 2)} | {_f(b['noanswer_rate'])} | "
            f"{_f(x['accuracy'], 2)} / {_f(x.get('realized_accuracy'), 2)} | {_f(allc.get('contact_agreement'))} "
            f"({_f(allc.get('chance_agreement'))}, {_f(allc.get('best_constant_agreement'))}) | "
            f"{_f(allc.get('contact_kappa'), 2)} | {_f(allc.get('vx_error'))} m/s | "
            f"{allc.get('falls', '-')}/{allc.get('executed', '-')} ({acc.get('falls', '-')}/{acc.get('executed', '-')}) |")
    return out


def main(folders: list[str]) -> None:
    print(HEADER)
    print("|" + "---|" * HEADER.count(" | ") + "---|")
    seen: set = set()
    for f in folders:
        for line in rows(Path(f), seen):
            print(line)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
