"""One student's row from its labels, by one command (issue 20): fine-tune, card, replay, ablation.

The steps every fine-tuned student in ``bench/students/`` went through, one after the other (each
needs both cores), into ``bench/students/NAME``:

1. ``saytap-eval finetune --student START --labels-from LABELS --seed S --out NAME/training``
   (PPO with the cloning term on the distill run's labels; resumed from its checkpoint when one
   is there), its output in ``NAME/training/finetune.log``; the weights move to ``NAME/policy.pt``.
2. The card, 2 seeds x 10 s (``python -m saytap_eval.sim.benchmark.card NAME --seeds 2``, with
   ``--compare`` when given): ``NAME/CARD.md`` and its CSVs (its output in
   ``NAME/training/card.log``); the learning curve comes from ``NAME/training/progress.csv``.
3. The replayed experiment with the reference's verdicts (``bench/replay_controllers.py
   --reference``), the student beside the ``--replay-policy`` controllers (default v4, the
   default controller): its tables in ``NAME/replay.md``.
4. The ablation row (``bench/distill_ablation.py --seeds 1``, beside v4): ``NAME/distill_ablation.md``
   (not ``ablation.md``: the card shows that one as the measured effect of a PPO ablation).

A step whose output is there and newer than the weights is not run again, so a stopped pipeline
goes on where it stopped; ``--dry-run`` prints the commands and which of them would run.

Usage::

    python bench/student_pipeline.py dagger-keep-ppo-fitmf8-8r \\
        --labels-from bench/students/dagger-keep-ppo-fitmf8-d8/training --seed 0 \\
        --compare bench/students/dagger-keep-ppo-fitmf8-4r
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _args import NAME, named_policies  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STUDENTS = ROOT / "bench" / "students"
START = STUDENTS / "dagger-keep-ppo"
BASELINE = {"v4": str(ROOT / "policy" / "v4" / "policy.pt")}


class Step(NamedTuple):  # not a dataclass: the tests load this file without registering it as a module
    """One step of the pipeline: its command, the file its output goes to, and the file that says it ran."""

    name: str
    command: list[str]
    log: Path
    done_when: Path

    def done(self, weights: Path) -> bool:
        """Whether the step's result is there and not older than the weights (the fine-tune's result is them)."""
        return (self.done_when.is_file() and weights.is_file()
                and self.done_when.stat().st_mtime >= weights.stat().st_mtime)


def plan(a: argparse.Namespace) -> list[Step]:
    """The four steps for ``a`` (the parsed arguments), in order; paths in the commands relative to the
    repository (the commands run there), so a reused replay folder's recorded weights path matches."""
    folder = STUDENTS / a.name
    training, weights, py = folder / "training", folder / "policy.pt", sys.executable
    finetune = [py, "-m", "saytap_eval", "finetune", "--student", _rel(a.student), "--labels-from", _rel(a.labels_from),
                "--iterations", str(a.iterations), "--seed", str(a.seed), "--out", _rel(training), *a.finetune_arg]
    if (training / "checkpoint.pt").is_file() and not weights.is_file():
        finetune.append("--resume")
    card = [py, "-m", "saytap_eval.sim.benchmark.card", _rel(folder), "--seeds", "2"]
    if a.compare:
        card += ["--compare", _rel(a.compare)]
    replay = [py, "bench/replay_controllers.py", "--out", _rel(a.replay_out), "--reference"]
    for name, path in {**a.replay_policy, a.name: weights}.items():
        replay += ["--policy", f"{name}={_rel(Path(path))}"]
    label = a.ablation_name or f"dagger-keep+ppo+dagger-{a.name.removeprefix('dagger-keep-ppo-')}+ppo"
    ablation = [py, "bench/distill_ablation.py", "--seeds", "1",
                *(x for name, path in BASELINE.items() for x in ("--policy", f"{name}={_rel(Path(path))}")),
                "--policy", f"{label}={_rel(weights)}"]
    return [Step("finetune", finetune, training / "finetune.log", weights),
            Step("card", card, training / "card.log", folder / "CARD.md"),
            Step("replay", replay, folder / "replay.md", folder / "replay.md"),
            Step("ablation", ablation, folder / "distill_ablation.md", folder / "distill_ablation.md")]


def run_step(step: Step, weights: Path) -> None:
    """Run ``step`` with its output in its log; the fine-tune's weights then move to ``weights``.

    Output goes to a ``.part`` file that replaces the log only when the step succeeded, so a failed
    or stopped step leaves no file that says it ran.
    """
    step.log.parent.mkdir(parents=True, exist_ok=True)
    part = step.log.with_name(step.log.name + ".part")
    with open(part, "w") as out:
        rc = subprocess.run(step.command, stdout=out, stderr=subprocess.STDOUT, cwd=ROOT).returncode
    if rc != 0:
        raise SystemExit(f"{step.name} failed (exit {rc}); its output: {part}")
    part.replace(step.log)
    if step.name == "finetune":
        adopt(weights)


def adopt(weights: Path) -> None:
    """Move the fine-tune's weights from its run folder (``training/``) to the student's ``policy.pt``."""
    shutil.move(str(weights.parent / "training" / "policy.pt"), weights)


def _rel(path: Path) -> str:
    """``path`` relative to the repository when it is inside it."""
    path = Path(path).resolve()
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def parse(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("name", help="the student's folder under bench/students/")
    ap.add_argument("--labels-from", type=Path, required=True, help="the distill run folder whose labels the cloning term uses")
    ap.add_argument("--student", type=Path, default=START,
                    help="the student it starts from (default bench/students/dagger-keep-ppo)")
    ap.add_argument("--seed", type=int, default=0, help="the fine-tune's seed")
    ap.add_argument("--iterations", type=int, default=170, help="fine-tune iterations (default 170, every student's)")
    ap.add_argument("--finetune-arg", action="append", default=[], metavar="ARG",
                    help="an argument passed on to saytap-eval finetune (repeatable, in order; "
                         "e.g. --finetune-arg=--termination --finetune-arg=-300)")
    ap.add_argument("--compare", type=Path, help="another student's folder shown beside this one on the card")
    ap.add_argument("--replay-out", type=Path, default=Path("runs/replay-students"),
                    help="the replay's run folders (one per controller; complete ones are reused)")
    ap.add_argument("--replay-policy", action="append", default=[], metavar="NAME=POLICY_PT",
                    help="a controller replayed beside the student (repeatable; default v4=policy/v4/policy.pt)")
    ap.add_argument("--ablation-name", help="the ablation row's name (default dagger-keep+ppo+dagger-<name>+ppo)")
    ap.add_argument("--dry-run", action="store_true", help="print the commands and whether each would run")
    a = ap.parse_args(argv)
    for key in ("labels_from", "student", "compare", "replay_out"):  # as given from here, run from the repository
        if getattr(a, key) is not None:
            setattr(a, key, getattr(a, key).resolve())
    if not NAME.fullmatch(a.name):
        ap.error(f"NAME {a.name!r}: letters, digits, _ . + - only (a folder under bench/students/)")
    for option, folder in (("--labels-from", a.labels_from), ("--student", a.student)):
        if not (folder / "policy.pt").is_file():
            ap.error(f"{option} {folder}: not a distill run folder (no policy.pt)")
    if not any((a.labels_from / "data").glob("round_*.npz")):
        ap.error(f"--labels-from {a.labels_from}: no data/round_*.npz (the labels are not committed: "
                 "run saytap-eval distill again with the settings its distill.json holds)")
    if a.compare is not None and not (a.compare / "benchmark_summary.csv").is_file():
        ap.error(f"--compare {a.compare}: no benchmark_summary.csv there (a carded controller's folder)")
    a.replay_policy = {k: Path(v).resolve() for k, v in named_policies(a.replay_policy, ap.error).items()} or dict(BASELINE)
    if a.name in a.replay_policy:
        ap.error(f"--replay-policy {a.name}: that is the student's own name")
    return a


def main(argv: list[str] | None = None) -> int:
    a = parse(argv)
    weights = STUDENTS / a.name / "policy.pt"
    if (weights.parent / "training" / "policy.pt").is_file() and not weights.is_file() and not a.dry_run:
        adopt(weights)  # stopped between the fine-tune and the move
    for step in plan(a):
        done = step.done(weights)
        if a.dry_run:
            print(f"{step.name:8s} {'done' if done else 'runs'}: {' '.join(step.command)} > {step.log}")
        elif done:
            print(f"{step.name}: done already ({_rel(step.done_when)})", flush=True)
        else:
            print(f"{step.name}: {' '.join(step.command)}", flush=True)
            run_step(step, weights)
            print(f"{step.name}: done, output in {_rel(step.log)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
