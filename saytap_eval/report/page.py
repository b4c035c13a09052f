"""Assemble the report page: jinja2 with autoescape (model text is untrusted), PNGs beside it, no
external scripts, fonts or styles."""

from __future__ import annotations

import os
import re
from pathlib import Path

import jinja2

from saytap_eval import __version__
from saytap_eval.errors import UsageError
from saytap_eval.language import paper
from saytap_eval.language.commands import all_commands, get_command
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
                         "extended": _extended_rows(run)})
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)

    language = report_tables([(run.label, run.records, run.summary) for run in runs], prices)
    html = env.from_string(_TEMPLATE.read_text()).render(
        sections=sections, paper=paper, commands=all_commands(), version=__version__, get_command=get_command,
        language=language)
    page = out / "index.html"
    page.write_text(html, encoding="utf-8")
    return page


def _provenance(run: RunData) -> dict:
    cfg = run.config
    ident = cfg.get("identity", {})
    prov = cfg.get("provider", {})
    versions = sorted({r.get("prompt_version") for r in run.records if r.get("prompt_version")})
    ctrl = next((r.get("controller") for r in run.records if r.get("controller")), None)
    return {"model": prov.get("model") or ident.get("model"), "provider": prov.get("provider"),
            "sampling": "replayed from recordings" if prov.get("provider") == "replay" else "sampled live",
            "recorded_with": prov.get("recorded_with") or {k: v for k, v in prov.items() if k != "provider"},
            "date": cfg.get("started"), "temperature": ident.get("temperature"), "trials": ident.get("trials"),
            "max_tokens": ident.get("max_tokens"), "prompt_versions": ", ".join(versions),
            "toolkit_version": cfg.get("toolkit_version"), "controller": ctrl or "not executed",
            "run_folder": str(run.path)}
