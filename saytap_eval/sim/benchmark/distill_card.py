"""The card's training part for a controller distilled from the reference (``sim/train/distill.py``).

It reads the run's ``progress.csv`` (one row per round) and draws the learning curve per round
and per family (issue 20, item 4): the student's agreement and falls on the fixed quick draws after
each round, and the teacher share (beta) the round's robots ran with.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

INTRO = (
    "Contact-pattern controller distilled from the reference MPC (`mpc`, policy/mpc/CARD.md) by behaviour "
    "cloning and DAgger (`saytap-eval distill`, `saytap_eval/sim/train/distill.py`). The teacher's labels are "
    "its joint targets held for a 50 Hz control step (`saytap_eval/sim/train/teacher.py`), the student's own "
    "action space; the teacher reads the true state, the student only its observation.")

NOT_FAMILIES = {"eval_agreement", "eval_falls"}


def learning_curve(progress: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fams = [c for c in progress.columns if c.startswith("eval_") and c not in NOT_FAMILIES]
    fig, ax = plt.subplots(1, 3, figsize=(15, 3.4))
    x = progress["labels"] / 1e3
    ax[0].plot(x, progress["eval_agreement"], "o-", label="student (quick draws)")
    ax[0].plot(x, progress["rollout_agreement"], "s--", label="round's mixed rollout")
    ax[0].set_title("contact agreement", fontsize=10)
    ax[0].legend(fontsize=7)
    ax[1].plot(x, progress["eval_falls"], "o-", label="student: share of draws that fall")
    ax[1].plot(x, progress["beta"], "s--", label="teacher share (beta)")
    ax[1].set_title("falls and teacher share", fontsize=10)
    ax[1].legend(fontsize=7)
    for c in fams:
        ax[2].plot(x, progress[c], "o-", lw=1.2, label=c[len("eval_"):])
    ax[2].set_title("student agreement by family", fontsize=10)
    ax[2].legend(fontsize=6, ncol=2)
    for a in ax:
        a.set_xlabel("teacher labels (thousands)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def teacher_changes(stored) -> list[list]:
    """A stored ``teacher_set``'s changes from today's reference ``MPCParams``, read by its date
    (``params.as_stored``: a field whose default changed since had its old value)."""
    from saytap_eval.sim.controllers.mpc.params import as_stored, changes

    return changes(as_stored(stored))


def progress_file(folder: Path) -> Path | None:
    """The controller's training curve: ``progress.csv`` in its folder, or in the run folder beside its
    weights (``training/``, where ``distill`` and ``finetune`` write it: bench/student_pipeline.py)."""
    return next((f for f in (folder / "progress.csv", folder / "training" / "progress.csv") if f.is_file()), None)


def training_section(folder: Path, meta: dict) -> str:
    d = meta.get("distill", {})
    lines = ["## Training",
             f"- {meta.get('rounds')} rounds, {meta.get('labels', 0):,} teacher labels; teacher share per round "
             f"(beta) {d.get('betas')}; {d.get('labels_per_round', 0):,} labels a round from {d.get('workers')} "
             f"workers; {d.get('epochs')} epochs of Adam (lr {d.get('learning_rate')}, batch {d.get('batch_size')}) "
             "on the aggregated data after each round, MSE through the double pass"]
    if d:
        mu = d.get("teacher_mu")
        sets = ", ".join(f"`{k}={v!r}`" for k, v in teacher_changes(d.get("teacher_set"))) or "none"
        targets = "fitted to the reference's four per step" if d.get("teacher_fit") else "for the step's first substep"
        lines.append(f"- teacher: holds position `{d.get('teacher_position')}`, heading {d.get('teacher_heading')}; "
                     f"friction {'friction_margin x the true one' if mu is None else mu}; latency compensation "
                     f"{d.get('teacher_latency', 0)}; targets {targets}; "
                     f"MPCParams changed from the reference's: {sets}")
    if d.get("init_from"):
        lines.append(f"- started from the student `{d['init_from']}` (the inputs both observations share keep "
                     "their weights, new ones start at zero); its labels are not in this run's data set")
    if meta.get("wall_s") is not None:
        lines.append(f"- wall time: {meta['wall_s'] / 60:.1f} min on {meta.get('machine', '?')} (CPU only), "
                     f"torch threads {meta.get('torch_threads', '?')}")
    if meta.get("config"):
        lines.append(f"- environment: `{json.dumps(meta['config'])}`")
    progress = progress_file(folder)
    if progress is None:
        return "\n".join(lines + ["- no `progress.csv` in this folder: no learning curve"])
    p = pd.read_csv(progress)
    learning_curve(p, folder / "learning_curve.png")
    lines += ["", "Per round: the student after the round's fit on the fixed quick draws (4 per wide family, 5 s, "
              "nominal, seed 0); `rollout` is the round's own robots under the mixed policy.", "",
              "| round | beta | labels | rollout agreement | rollout falls | fit loss | student agreement | "
              "student falls | collect (s) | fit (s) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in p.to_dict("records"):
        lines.append(f"| {r['round']} | {r['beta']:g} | {r['labels']:,} | {r['rollout_agreement']:.3f} | "
                     f"{r['rollout_falls']} of {r['rollout_episodes']} episodes | {r['fit_loss']:.3f} | "
                     f"{r['eval_agreement']:.3f} | {r['eval_falls']:.0%} | {r['collect_s']:.0f} | {r['fit_s']:.0f} |")
    return "\n".join(lines + ["", "![learning curve](learning_curve.png)"])


def labels_section(meta: dict, folder: Path) -> list[str]:
    """A fine-tune's cloning labels (``finetune --labels-from``): the DAgger rounds that made them,
    their student's agreement and falls per round and per family (issue 20, item 4), drawn into the
    card's folder as ``labels_curve.png`` when the labels' run folder is at hand (a checkout's
    ``bench/students/``; the path is the one the fine-tune recorded)."""
    src = (meta.get("init_from") or {}).get("labels_from")
    if not src:
        return []
    progress = progress_file(Path(src))
    rows = pd.read_csv(progress) if progress is not None else None
    if rows is None or "eval_agreement" not in rows or rows.empty:
        return [f"- cloning labels: `{src}` (no DAgger rounds' `progress.csv` there: no per-round curve)"]
    learning_curve(rows, folder / "labels_curve.png")
    last = rows.iloc[-1]
    return [f"- cloning labels: `{src}`, {len(rows)} DAgger rounds, {int(last['labels']):,} teacher labels; their "
            f"student after the last round: agreement {last['eval_agreement']:.3f} on the quick draws, "
            f"{last['eval_falls']:.1%} of them fallen", "", "![the cloning labels' DAgger rounds](labels_curve.png)"]
