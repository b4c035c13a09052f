"""Assemble the report page: jinja2 with autoescape (model text is untrusted), PNGs beside it, no
external scripts, fonts or styles."""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import jinja2

from saytap_eval import __version__
from saytap_eval.errors import UsageError
from saytap_eval.language import paper
from saytap_eval.language.commands import all_commands, get_command
from saytap_eval.language.constants import CONTROL_HZ
from saytap_eval.language.judge import trial_key
from saytap_eval.language.realized import describe_fields
from saytap_eval.paths import report_template, reports_dir
from saytap_eval.report import figures
from saytap_eval.report.load import RunData, load_run
from saytap_eval.runs.summary import report_tables

SIM_EXAMPLES = (10, 6, 20)  # the prompt's three examples as commands: trot slowly, bound in place, pace backward fast
_TEMPLATE = report_template()


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-")[:60] or "run"


def _closed_loop_rows(run: RunData) -> list[dict]:
    rows = []
    for iface, e in run.summary["interfaces"].items():
        for cid, pc in sorted(e["per_command"].items(), key=lambda kv: int(kv[0])):
            cl = pc.get("closed_loop")
            if cl:
                rows.append({"interface": iface, "command": int(cid), "text": get_command(int(cid)).text, **cl,
                             "template_accuracy": pc.get("accuracy"), "realized_accuracy": pc.get("realized_accuracy")})
    return rows


def _extended_rows(run: RunData) -> list[dict]:
    """Per executed-or-not trial of the extended commands: the paper's observed motion beside what the robot did."""

    ran = any(r.get("sim") for r in run.records)
    rows = []
    for r in run.records:
        if r["command"] in paper.OBSERVED and r.get("status") == "ok":
            sim = r.get("sim") or {}
            robot = describe_fields(sim) if ran else "closed loop not run"
            rows.append({"interface": r["interface"], "command": r["command"], "text": get_command(r["command"]).text,
                         "trial": r["trial"], "paper": paper.OBSERVED[r["command"]], "verdict": r.get("verdict"),
                         "realized_verdict": sim.get("realized_verdict") or ("incorrect" if ran else "-"),
                         "robot": robot, "reason": sim.get("realized_reason") or ""})
    return sorted(rows, key=lambda x: (x["command"], x["interface"], x["trial"]))


def _sim_views(run: RunData, out: Path, tag: str) -> list[dict]:
    views = []
    if not run.series:
        return views
    for iface in run.summary["interfaces"]:
        for cid in SIM_EXAMPLES:
            executed = [r for r in run.records if r["interface"] == iface and r["command"] == cid
                        and trial_key(iface, cid, r['trial']) in run.series]
            # show a correct answer when there is one, else whatever was executed
            cands = sorted(executed, key=lambda r: r.get("verdict") != "correct")
            if not cands:
                continue
            r = cands[0]
            name = f"sim_{tag}_{iface}_{cid}_{r['trial']}.png"
            sim = r.get("sim_row", {})
            title = (f"{iface}, \"{get_command(cid).text}\" (trial {r['trial']}, {r['verdict']}): contact "
                     f"{sim.get('contact_agreement', float('nan')):.2f}, status {sim.get('sim_status', '?')}")
            figures.sim_view(run.series[trial_key(iface, cid, r['trial'])], r["velocity"], out / name, title)
            views.append({"png": name, "title": title})
    return views


def _clips(run: RunData, out: Path, tag: str) -> dict:
    """The run's clips beside the desired and realized contacts of the same seconds, and their verdicts.

    Each clip and its poster are copied next to the page (the run folder's files, found through
    ``runs.folder.read_clips``); the raster is drawn from ``sim_series.npz`` over the clip's steps.
    """
    index = run.clips
    if not index:
        return {"note": None, "shown": []}
    by_key = {trial_key(r["interface"], r["command"], r["trial"]): r for r in run.records}
    items = []
    for c in index.get("clips", []):
        r, series = by_key.get(c.get("key")), run.series.get(c.get("key"))
        if r is None or series is None:
            continue
        video = f"clip_{tag}_{c['file']}"
        shutil.copyfile(c["path"], out / video)
        poster = None
        if c.get("poster") and (c["path"].parent / c["poster"]).is_file():
            poster = f"clip_{tag}_{c['poster']}"
            shutil.copyfile(c["path"].parent / c["poster"], out / poster)
        raster = f"clipraster_{tag}_{Path(c['file']).stem}.png"
        first, end = int(c["first_step"]), int(c["end_step"])
        tail = int(c.get("after_fall_steps") or 0)
        width, height = figures.clip_raster(series[1], series[2], first, end, out / raster, tail)
        sim, ref = r.get("sim") or {}, r.get("reference") or {}
        items.append({
            "video": video, "poster": poster, "raster": raster, "raster_width": width, "raster_height": height,
            "interface": r["interface"], "command": r["command"], "text": get_command(r["command"]).text,
            "trial": r["trial"], "template": r.get("template") or [], "velocity": r.get("velocity"),
            "t0": first / CONTROL_HZ, "t1": end / CONTROL_HZ, "fell": bool(c.get("fell")), "tail_s": tail / CONTROL_HZ,
            "fall_time_s": sim.get("fall_time_s"), "verdict": r.get("verdict"), "reason": r.get("reason") or "",
            "realized_verdict": sim.get("realized_verdict") or "-", "realized_reason": sim.get("realized_reason") or "",
            "reference_verdict": ref.get("realized_verdict"), "reference_reason": ref.get("realized_reason") or "",
            "feasibility": r.get("feasibility"), "contacts_match": c.get("contacts_match", True),
            "agreement": sim.get("contact_agreement")})
    note = index.get("note") if index.get("status") != "ok" else None
    return {"note": note, "shown": items, "backend": index.get("backend"), "status": index.get("status")}


def controller_name(ctrl: dict | None) -> str:
    """A controller as a reader knows it: its folder's name under policy/ (``v4``), else its kind."""
    if not ctrl:
        return "not executed"
    path = ctrl.get("path")
    if path:
        return Path(str(path)).parent.name or str(ctrl.get("policy"))
    return str(ctrl.get("policy") or "?")


def _controller_row(ctrl: dict | None) -> str:
    if not ctrl:
        return "not executed"
    parts = [controller_name(ctrl)]
    if ctrl.get("path"):
        p = Path(str(ctrl["path"]))
        parts.append(f"({ctrl.get('policy')}, {p.parent.name}/{p.name}")
        details = []
        if ctrl.get("iterations"):
            details.append(f"{ctrl['iterations']} PPO iterations")
        if ctrl.get("env_steps"):
            details.append(f"{ctrl['env_steps'] / 1e6:.1f} M environment steps")
        parts[-1] += (", " + ", ".join(details) if details else "") + ")"
    return " ".join(parts)


def _glance(run: RunData) -> list[dict]:
    """The run's answer in one row per interface: accuracies with intervals, falls and the controller."""
    ctrl = next((r.get("controller") for r in run.records if r.get("controller")), None)
    rows = []
    for iface, e in run.summary["interfaces"].items():
        b, cl = e.get("basic", {}), (e.get("closed_loop") or {}).get("all") or {}
        acl = (e.get("closed_loop") or {}).get("accepted") or {}
        ref = e.get("reference") or {}
        rows.append({"interface": iface, "accuracy": b.get("accuracy"), "ci": b.get("ci95") or [None, None],
                     "realized": b.get("realized_accuracy"), "realized_ci": b.get("realized_ci95") or [None, None],
                     "executed": cl.get("executed"), "falls": cl.get("falls"), "accepted_executed": acl.get("executed"),
                     "accepted_falls": acl.get("falls"), "declined": cl.get("declined") or 0,
                     "feasible": ref.get("feasible_share"),
                     "controller": controller_name(ctrl), "paper": paper.OVERALL.get(iface)})
    return rows


def _rows(prefix: str, value, out: list) -> None:
    """Nested dicts and lists as (dotted key, value) rows."""
    if isinstance(value, dict):
        for k, v in value.items():
            _rows(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(value, list) and any(isinstance(v, (dict, list)) for v in value):
        for k, v in enumerate(value):
            _rows(f"{prefix}[{k}]", v, out)
    else:
        out.append((prefix, ", ".join(map(str, value)) if isinstance(value, list) else value))


MARKER = ".saytap-eval-report"  # written into every report folder: the folder may be written again
_SIGNATURE = "<title>saytap-eval report</title>"  # a report folder from before the marker existed


def is_report_folder(out: Path) -> bool:
    """Whether ``out`` holds a report this tool wrote (its marker, or an index.html of ours)."""
    if (out / MARKER).is_file():
        return True
    try:
        with open(out / "index.html", encoding="utf-8", errors="replace") as fh:
            return _SIGNATURE in fh.read(4096)
    except OSError:
        return False


def check_report_out(out: Path) -> None:
    """Refuse, before anything is read or written, a report folder that must not be written.

    Like ``run --out``: a file, a dangling symlink and a folder that holds other things are refused
    (its ``index.html`` would be overwritten); an empty or missing folder, or a report folder this
    tool wrote, is written (again).

    Raises:
        UsageError: the folder is refused; the message says why and what it holds.
    """
    out = Path(out)
    if out.is_symlink() and not out.exists():
        raise UsageError(f"report --out {out}: a dangling symlink (to {os.readlink(out)}); give another folder")
    if not out.exists():
        return
    if not out.is_dir():
        raise UsageError(f"report --out {out}: is a file, not a folder")
    entries = sorted(p.name for p in out.iterdir())
    if entries and not is_report_folder(out):
        raise UsageError(f"report --out {out}: the folder is not empty and is not a saytap-eval report "
                         f"(holds {', '.join(entries[:3])}{', ...' if len(entries) > 3 else ''}); "
                         "refusing to overwrite its files")


def write_report(run_dirs: list[Path], out: Path | None = None, prices: dict | None = None) -> Path:
    """Write ``index.html`` and its PNGs for one or more run folders; returns the page's path.

    ``prices`` (``harness.summary.load_prices``) adds the cost of each run; two runs get a paired comparison.
    """
    out = Path(out) if out else reports_dir() / _slug("+".join(Path(p).name for p in run_dirs))
    check_report_out(out)
    runs = [load_run(Path(p)) for p in run_dirs]
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text(f"written by saytap-eval {__version__}; report may write this folder again\n")
    figures.accuracy_figure(runs, out / "accuracy.png")
    sections = []
    for k, run in enumerate(runs):
        tag = f"r{k}"
        rasters = []
        for iface in run.summary["interfaces"]:
            name = f"templates_{tag}_{iface}.png"
            figures.template_raster([r for r in run.records if r["interface"] == iface], out / name,
                                    f"{run.label}, interface {iface}")
            rasters.append({"interface": iface, "png": name})
        wrong = [r for r in run.records if r.get("verdict") in ("incorrect", "noanswer") or r.get("status") == "error"]
        sections.append({"run": run, "rasters": rasters, "wrong": wrong, "sim_views": _sim_views(run, out, tag),
                         "closed_loop": _closed_loop_rows(run), "provenance": _provenance(run),
                         "extended": _extended_rows(run), "glance": _glance(run), "clips": _clips(run, out, tag)})
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)

    language = report_tables([(run.label, run.records, run.summary) for run in runs], prices)
    html = env.from_string(_TEMPLATE.read_text()).render(
        sections=sections, paper=paper, commands=all_commands(), version=__version__, get_command=get_command,
        language=language)
    page = out / "index.html"
    page.write_text(html, encoding="utf-8")
    return page


def _provenance(run: RunData) -> list[tuple[str, object]]:
    """The run's provenance as readable (name, value) rows; nested records (``recorded_with``) one row a field."""
    cfg = run.config
    ident = cfg.get("identity", {})
    prov = cfg.get("provider", {})
    versions = sorted({r.get("prompt_version") for r in run.records if r.get("prompt_version")})
    ctrl = next((r.get("controller") for r in run.records if r.get("controller")), None)
    walked = next((r["reference"] for r in run.records if r.get("reference")), {})
    ref = walked.get("controller")
    if walked.get("settings_id"):
        ref = f"{ref} (settings {walked['settings_id']})"
    rows: list[tuple[str, object]] = [
        ("model", prov.get("model") or ident.get("model")), ("provider", prov.get("provider")),
        ("sampling", "replayed from recordings" if prov.get("provider") == "replay" else "sampled live"),
        ("date", cfg.get("started")), ("temperature", ident.get("temperature")), ("trials", ident.get("trials")),
        ("max_tokens", ident.get("max_tokens")), ("prompt_versions", ", ".join(versions)),
        ("judge_version", ident.get("judge_version")), ("toolkit_version", cfg.get("toolkit_version")),
        ("controller", _controller_row(ctrl)), ("reference controller", ref or "not run"),
        ("closed loop", f"{ident.get('sim_seconds')} s per template, dynamics {ident.get('sim_dynamics', 'nominal')}, "
                        f"seed {ident.get('sim_seed', 0)}" if ident.get("simulate") else "not run"),
        ("run_folder", Path(str(run.path)).name)]
    recorded = prov.get("recorded_with") or {k: v for k, v in prov.items() if k != "provider"}
    _rows("recorded_with", recorded, rows)
    return rows
