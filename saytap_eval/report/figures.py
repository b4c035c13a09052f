"""The report's PNGs (matplotlib, Agg): accuracy like the paper's Fig. 5, template rasters, Fig. 6 views."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from saytap_eval.language import paper
from saytap_eval.language.commands import all_commands
from saytap_eval.language.constants import CONTROL_HZ, SAYTAP_FOOT_ORDER
from saytap_eval.language.interfaces import names
from saytap_eval.report.load import RunData

PALETTE = ("#2b6cb0", "#dd6b20", "#38a169", "#805ad5", "#d53f8c", "#319795", "#b7791f", "#4a5568")


class _RegistryColours(Mapping):
    """Interface -> colour by its place in the interface registry (built-ins, then plugins), so no
    interface is named here and a plugin gets a colour of its own."""

    def __getitem__(self, iface: str) -> str:
        order = names()
        if iface not in order:
            raise KeyError(iface)
        return PALETTE[order.index(iface) % len(PALETTE)]

    def __iter__(self):
        return iter(names())

    def __len__(self) -> int:
        return len(names())


COLORS = _RegistryColours()


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def accuracy_figure(runs: list[RunData], path: Path) -> None:
    """Overall accuracy per interface with 95% intervals, then one panel per command; paper's GPT-4 beside.

    Each interface gets its template bar (solid: did the model write a correct template?) and, when
    the run executed its templates, its realized bar (dotted: did the robot's motion pass the same
    checker? ``saytap_eval/language/realized.py``); hatched bars are the paper's template accuracy.
    """
    plt = _plt()
    cmds = all_commands()
    fig, axes = plt.subplots(6, 6, figsize=(15, 13))
    axes = axes.ravel()
    # bars grouped by interface, runs side by side; a later run's bars are lighter (same interface colour)
    ifaces_all = list(dict.fromkeys(i for run in runs for i in run.summary["interfaces"]))
    bars = [(run, iface) for iface in ifaces_all for run in runs if iface in run.summary["interfaces"]]
    shade = {id(run): 1.0 if k == 0 else 0.45 for k, run in enumerate(runs)}
    realized = any("realized_accuracy" in run.summary["interfaces"][i]["basic"] for run, i in bars)
    per = 2 if realized else 1
    width = 0.8 / (per * len(bars) + 1)

    def bar(ax, x, v, err, colour, **style):
        yerr = None if err is None or v is None else np.array([[v - err[0]], [err[1] - v]])
        ax.bar(x, 0 if v is None else v, width, color=colour, yerr=yerr, capsize=2, **style)
        ax.text(x, min(1.0, (v or 0) + 0.03), "-" if v is None else f"{v:.1f}", ha="center", fontsize=5)

    def panel(ax, title, vals, paper_vals):
        for j, ((run, iface), (v, err, rv, rerr)) in enumerate(zip(bars, vals)):
            colour = COLORS.get(iface, "gray")
            bar(ax, per * j * width, v, err, colour, alpha=shade[id(run)])
            if realized:
                bar(ax, (per * j + 1) * width, rv, rerr, "white", edgecolor=colour, hatch="....")
        ifaces = list(dict.fromkeys(i for _, i in bars))
        for j, iface in enumerate(ifaces):
            pv = paper_vals.get(iface)
            if pv is not None:
                x = (per * len(bars) + j * 0.6) * width
                ax.bar(x, pv, width * 0.6, color="white", edgecolor=COLORS.get(iface, "gray"), hatch="///")
        ax.set_ylim(0, 1.05)
        ax.set_xticks([])
        ax.set_title(title, fontsize=7)
        ax.tick_params(labelsize=6)

    def ci(c):
        return c if c and c[0] is not None else None

    overall = []
    for run, iface in bars:
        b = run.summary["interfaces"][iface]["basic"]
        overall.append((b["accuracy"], ci(b["ci95"]), b.get("realized_accuracy"), ci(b.get("realized_ci95"))))
    panel(axes[0], "overall (commands 1-25)", overall, paper.OVERALL)
    for k, c in enumerate(cmds, start=1):
        pcs = [run.summary["interfaces"][i]["per_command"].get(str(c.id), {}) for run, i in bars]
        vals = [(pc.get("accuracy"), None, pc.get("realized_accuracy"), None) for pc in pcs]
        pv = {i: paper.PER_COMMAND[i].get(c.id) for i in paper.PER_COMMAND} if c.kind == "basic" else {}
        panel(axes[k], f"{c.id}. {c.text[:34]}", vals, pv)
    for ax in axes[len(cmds) + 1:]:
        ax.axis("off")
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLORS.get(i, "gray"), alpha=shade[id(run)]) for run, i in bars]
    labels = [f"{run.label}: {i}, template" for run, i in bars]
    if realized:
        handles += [plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="k", hatch="....")]
        labels += ["realized motion (same checker), same interface colour"]
    handles += [plt.Rectangle((0, 0), 1, 1, facecolor="white", edgecolor="k", hatch="///")]
    labels += ["paper (GPT-4), same interface colour"]
    fig.legend(handles, labels, loc="lower right", fontsize=8, ncol=1)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def template_raster(records: list[dict], path: Path, title: str) -> None:
    """Every answer's template as a small raster: rows FL, FR, RL, RR, time across; gray = no template."""
    plt = _plt()
    by_cmd: dict[int, dict[int, list[str] | None]] = {}
    for r in records:
        by_cmd.setdefault(r["command"], {})[r["trial"]] = r.get("template")
    cmds = sorted(by_cmd)
    trials = max((max(v) for v in by_cmd.values()), default=0) + 1
    width = max([len(t[0]) for v in by_cmd.values() for t in v.values() if t] + [26])
    cell_w, cell_h = width + 3, 6
    img = np.full((len(cmds) * cell_h, trials * cell_w), 0.85)
    for a, cid in enumerate(cmds):
        for tr in range(trials):
            t = by_cmd[cid].get(tr)
            y, x = a * cell_h, tr * cell_w
            img[y:y + 4, x:x + width] = 0.6
            if t:
                arr = np.array([[int(ch) for ch in row] for row in t], dtype=float)
                img[y:y + 4, x:x + arr.shape[1]] = 1.0 - arr  # 1 (on the ground) drawn black
    fig, ax = plt.subplots(figsize=(min(18, 2 + trials * cell_w / 12), 1 + len(cmds) * 0.32))
    ax.imshow(img, cmap="gray", vmin=0, vmax=1, aspect="auto", interpolation="nearest")
    ax.set_yticks([a * cell_h + 1.5 for a in range(len(cmds))], [str(c) for c in cmds], fontsize=7)
    ax.set_xticks([tr * cell_w + width / 2 for tr in range(trials)], [f"trial {tr}" for tr in range(trials)], fontsize=7)
    ax.set_ylabel("command id (rows FL, FR, RL, RR)")
    ax.set_title(title + "   (black = foot on the ground)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def sim_view(series: tuple, command_vx: float, path: Path, title: str) -> None:
    """Figure 6's view: forward velocity against the command, desired and realized patterns."""
    plt = _plt()
    vx, desired, realized = series
    n = int(np.isfinite(vx).sum())
    t = np.arange(n) / CONTROL_HZ
    fig, ax = plt.subplots(3, 1, figsize=(7, 4.2), sharex=True, gridspec_kw={"height_ratios": [1.4, 1, 1]})
    ax[0].plot(t, vx[:n], lw=1.1)
    ax[0].axhline(command_vx, color="k", ls="--", lw=1)
    ax[0].set_ylabel("$v_x$ (m/s)", fontsize=8)
    ax[0].set_title(title, fontsize=9)
    end = n / CONTROL_HZ if n else 1.0
    for a, grid, name in ((ax[1], desired, "desired"), (ax[2], realized, "realized")):
        a.imshow(grid[:, :n], aspect="auto", cmap="Greys", vmin=0, vmax=1, interpolation="nearest",
                 extent=[0, end, 3.5, -0.5])
        a.set_yticks(range(4), SAYTAP_FOOT_ORDER, fontsize=7)
        a.set_ylabel(name, fontsize=8)
    ax[2].set_xlabel("time (s)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot(result, path: Path, title: str = "") -> None:
    """Figure 6's view of one ``SimResult`` (``saytap-eval simulate --plot``)."""
    title = title or (f"contact agreement {result.contact_agreement:.2f} (all feet down: {result.chance_agreement:.2f}), "
                      f"status {result.status}")
    sim_view((result.vx, result.desired, result.realized), result.command_vx, path, title)


CELL_W, CELL_H, GAP_H = 3, 9, 6  # the clip raster's pixels per control step, per foot row, between the two blocks
STANCE_RGB, SWING_RGB, DIFFER_RGB, GAP_RGB = (30, 30, 30), (255, 255, 255), (221, 107, 32), (200, 200, 200)


def clip_raster(desired, realized, first: int, end: int, path: Path, tail: int = 0) -> tuple[int, int]:
    """The desired (top 4 rows) and realized (bottom 4 rows) contacts of steps [first, end) as a bare PNG.

    One column of ``CELL_W`` pixels per control step and nothing else (no axes), so a point at
    fraction f of the image's width is fraction f of the clip: the page's cursor relies on it.
    Black: foot on the ground; orange: realized differs from desired; ``tail`` gray columns after
    the last step (a clip that goes on past a fall, unmeasured). Returns (width, height).
    """
    from PIL import Image

    d = np.asarray(desired)[:, first:end].astype(bool)
    r = np.asarray(realized)[:, first:end].astype(bool)
    n = d.shape[1]
    img = np.empty((8 * CELL_H + GAP_H, n * CELL_W, 3), dtype=np.uint8)
    img[:] = GAP_RGB
    for row in range(4):
        top = np.where(d[row][:, None], STANCE_RGB, SWING_RGB)
        bot = np.where(r[row][:, None], STANCE_RGB, SWING_RGB)
        bot = np.where((r[row] != d[row])[:, None], DIFFER_RGB, bot)
        y0, y1 = row * CELL_H, 4 * CELL_H + GAP_H + row * CELL_H
        img[y0 + 1:y0 + CELL_H, :] = np.repeat(top, CELL_W, axis=0)[None].astype(np.uint8)
        img[y1 + 1:y1 + CELL_H, :] = np.repeat(bot, CELL_W, axis=0)[None].astype(np.uint8)
    if tail:
        img = np.concatenate([img, np.full((img.shape[0], tail * CELL_W, 3), GAP_RGB, dtype=np.uint8)], axis=1)
    Image.fromarray(img).save(path, optimize=True)
    return img.shape[1], img.shape[0]
