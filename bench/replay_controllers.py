"""Controllers on the same replayed answers: the README's rule for the default controller (issue 9).

Runs the replayed experiment (``saytap-eval run --model replay --interface all --answer-format
both``) once per controller, each into its own run folder, and prints, per interface and answer
format, how many checker-accepted templates each controller realizes (the realized pattern passes
the same checker, paper Sec. 4.2) and how many of them fall, with the ratio to the first
controller. The default changes when a controller realizes at least as many and falls less
(README, Controllers). The suites (``saytap-eval bench-controller``) measure the controller on
generated templates; this measures it on the templates models actually wrote.

Usage::

    python bench/replay_controllers.py --out /tmp/replay_ctl \\
        --policy paper=policy/paper/policy.pt --policy v3=policy/v3/policy.pt
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

from saytap_eval.runfolder import is_run_folder, read_trials


def run(name: str, policy: str, out: Path, seconds: float) -> list[Path]:
    """The replayed experiment with ``policy`` into ``out/name`` (and its ``-structured`` twin); reused when there."""
    folder = out / name
    folders = [folder, folder.with_name(name + "-structured")]
    if not all(is_run_folder(f) and (f / "summary.json").exists() for f in folders):
        cmd = [sys.executable, "-m", "saytap_eval.cli", "run", "--interface", "all", "--answer-format", "both",
               "--policy", policy, "--out", str(folder), "--no-report", "--quiet", "--sim-seconds", str(seconds)]
        subprocess.run(cmd, check=True)
    return folders


def tally(folders: list[Path]) -> dict[tuple[str, str], dict[str, int]]:
    """(interface, format) -> accepted, realized, falls_accepted, falls: counts over the run's trials."""
    out: dict[tuple[str, str], dict[str, int]] = {}
    for folder in folders:
        fmt = "structured" if folder.name.endswith("-structured") else "free"
        for r in read_trials(folder):
            if not r.sim or r.sim.get("status") not in ("ok", "fell"):  # executed (a fall is a result)
                continue
            c = out.setdefault((r.interface, fmt), dict(accepted=0, realized=0, falls_accepted=0, falls=0))
            accepted = r.verdict == "correct"
            c["accepted"] += accepted
            c["realized"] += accepted and r.sim.get("realized_verdict") == "correct"
            c["falls"] += bool(r.sim.get("fell"))
            c["falls_accepted"] += accepted and bool(r.sim.get("fell"))
    return out


def markdown(tallies: dict[str, dict]) -> str:
    """One row per interface and format, a column group per controller, ratios to the first."""
    names = list(tallies)
    keys = sorted({k for t in tallies.values() for k in t})
    head = ["interface", "format", "accepted"] + [f"{n} realized" for n in names] + \
        [f"{n} x {names[0]}" for n in names[1:]] + [f"{n} falls (accepted / all)" for n in names]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    total = {n: dict(accepted=0, realized=0, falls_accepted=0, falls=0) for n in names}
    for key in keys + [("all", "both")]:
        if key == ("all", "both"):
            rows = total
        else:
            rows = {n: tallies[n].get(key, dict(accepted=0, realized=0, falls_accepted=0, falls=0)) for n in names}
            for n in names:
                for k, v in rows[n].items():
                    total[n][k] += v
        base = rows[names[0]]["realized"]
        ratios = [f"{rows[n]['realized'] / base:.2f}" if base else "-" for n in names[1:]]
        cells = [key[0], key[1], str(rows[names[0]]["accepted"])] + [str(rows[n]["realized"]) for n in names] + \
            ratios + [f"{rows[n]['falls_accepted']} / {rows[n]['falls']}" for n in names]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python bench/replay_controllers.py", description=__doc__.split("\n")[0])
    ap.add_argument("--policy", action="append", required=True, metavar="NAME=POLICY_PT",
                    help="a controller to compare (repeat; the first is the reference)")
    ap.add_argument("--out", required=True, help="one run folder per controller goes here (reused when complete)")
    ap.add_argument("--sim-seconds", type=float, default=10.0)
    args = ap.parse_args(argv)
    pairs = []
    for text in args.policy:
        name, eq, path = text.partition("=")
        if not eq or not name or not Path(path).is_file():
            ap.error(f"--policy {text}: expected NAME=POLICY_PT with an existing file")
        pairs.append((name, path))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tallies = {name: tally(run(name, path, out, args.sim_seconds)) for name, path in pairs}
    print(markdown(tallies))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
