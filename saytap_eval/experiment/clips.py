"""Rendered clips of the closed loop for the report (issue 24), made after the physics.

Per interface and command, the first accepted template (checker-correct, executed; lowest trial
number) is re-simulated with the run's controller, seed and dynamics (``sim.render.replay``,
keeping every pose), its contacts checked against the ones the closed loop stored, and a window of
it drawn into ``clips/`` of the run folder (``sim.render.clips``: seconds 1-5, or the seconds
ending at a fall and 0.6 s past it) by two worker processes. ``clips/clips.json`` says how it went; where no GL
backend works it says so in one line and nothing else of the run changes. Rendering never fails a
run: any error becomes that line.
"""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Callable

import numpy as np

from saytap_eval.language.judge import trial_key
from saytap_eval.language.template import Template
from saytap_eval.runs.folder import clip_path, read_series, write_clips_index
from saytap_eval.sim.controllers.base import Policy
from saytap_eval.sim.render.clips import FPS, ClipJob, clip_window, render_jobs
from saytap_eval.sim.render.gl import choose_backend
from saytap_eval.sim.render.replay import replay

PROCESSES = 2
AFTER_FALL_S = 0.6  # a clip of a fall goes on this long past it (drawn, not measured: sim.render.replay)
MAX_CLIPS = 60  # per run: 30 commands x 2 interfaces; the main job (one interface) makes at most 30


def choose(records: list[dict]) -> list[dict]:
    """The trials that get a clip: per (interface, command), the accepted executed trial with the lowest number."""
    chosen: dict[tuple, dict] = {}
    for r in sorted(records, key=lambda r: (r["interface"], r["command"], r["trial"])):
        if r.get("verdict") == "correct" and r.get("template") and r.get("sim"):
            chosen.setdefault((r["interface"], r["command"]), r)
    return list(chosen.values())[:MAX_CLIPS]


def _name(r: dict) -> str:
    iface = re.sub(r"[^A-Za-z0-9_-]+", "-", r["interface"]) or "interface"
    return f"{iface}_{r['command']}_{r['trial']}.mp4"


def add_clips(records: list[dict], out: Path, seconds: float, controller=None, dynamics: str = "nominal",
              seed: int = 0, say: Callable[..., None] = print, processes: int = PROCESSES) -> dict:
    """Render the chosen trials' clips into ``out/clips/`` and write its index; returns the index.

    ``seconds``, ``controller``, ``dynamics`` and ``seed`` are the closed loop's own.
    """
    t0 = time.perf_counter()
    try:
        index = _make(records, Path(out), seconds, controller, dynamics, seed, processes)
    except Exception as exc:  # a clip is never worth a failed run
        first = str(exc).strip().splitlines()[0][:300] if str(exc).strip() else ""
        index = {"status": "failed", "note": f"clips could not be rendered ({type(exc).__name__}: {first})",
                 "clips": []}
    index["seconds_spent"] = round(time.perf_counter() - t0, 1)
    write_clips_index(out, index)
    if index["status"] == "ok":
        n = len(index["clips"])
        frames = sum(c["frames"] for c in index["clips"])
        say(f"clips: {n} rendered ({frames} frames, {index['ms_per_frame']} ms a frame, "
            f"{index['bytes'] / 1e6:.1f} MB) in {index['seconds_spent']} s with {index['backend']}")
    else:
        say(f"clips: {index['note']}")
    return index


def _make(records: list[dict], out: Path, seconds: float, controller, dynamics: str, seed: int, processes: int) -> dict:
    if controller is None:
        from saytap_eval.sim.controllers.names import resolve_controller

        controller = resolve_controller(None)
    if not isinstance(controller, Policy):
        return {"status": "unavailable", "clips": [],
                "note": f"no clips: the run's controller {controller.describe().get('policy')} steps its own physics "
                        "and keeps no poses (clips re-simulate a learned controller)"}
    picks = choose(records)
    if not picks:
        return {"status": "none", "clips": [], "note": "no clips: no accepted template was executed"}
    backend, note = choose_backend()
    if backend is None:
        return {"status": "unavailable", "clips": [], "note": f"no clips: {note}"}
    windows = [clip_window(int(r["sim"]["steps"]), bool(r["sim"].get("fell"))) for r in picks]
    templates = [Template.from_rows(r["template"], r["velocity"]) for r in picks]
    t0 = time.perf_counter()
    replays = replay(templates, controller, seconds, seed=seed, dynamics=dynamics, max_steps=[e for _, e in windows],
                     tail_s=AFTER_FALL_S)
    replay_s = time.perf_counter() - t0
    series = read_series(out)
    jobs, entries = [], []
    for r, (first, end), rp in zip(picks, windows, replays):
        key = trial_key(r["interface"], r["command"], r["trial"])
        stored = series.get(key)
        m = min(end, rp.steps)
        match = (stored is not None and rp.steps == end
                 and bool(np.array_equal(np.asarray(stored[2])[:, :m], rp.realized[:, :m])))
        name = _name(r)
        poster = name.rsplit(".", 1)[0] + ".png"
        qpos, contacts, tail = rp.qpos, rp.realized, 0
        if rp.after_fall is not None and rp.steps == end:  # the clip goes on past the fall to show it
            tail = len(rp.after_fall)
            qpos, contacts = np.concatenate([qpos, rp.after_fall]), np.concatenate([contacts, rp.after_fall_contacts], 1)
        jobs.append(ClipJob(qpos, contacts, first, min(end, rp.steps) + tail, clip_path(out, name), FPS,
                            clip_path(out, poster)))
        entries.append({"key": key, "interface": r["interface"], "command": r["command"], "trial": r["trial"],
                        "file": name, "poster": poster, "first_step": first, "end_step": min(end, rp.steps), "fps": FPS,
                        "fell": bool(r["sim"].get("fell")), "after_fall_steps": tail, "contacts_match": match})
    t1 = time.perf_counter()
    results = render_jobs(jobs, backend, processes)
    render_s = time.perf_counter() - t1
    for e, res in zip(entries, results):
        e.update(frames=res["frames"], bytes=res["bytes"], ms_per_frame=res["ms_per_frame"], encode_s=res["encode_s"])
    frames = sum(e["frames"] for e in entries)
    return {"status": "ok", "backend": backend, "note": note, "clips": entries, "processes": processes,
            "replay_s": round(replay_s, 2), "render_s": round(render_s, 2),
            "ms_per_frame": round(float(np.mean([e["ms_per_frame"] for e in entries])), 1),
            "frames": frames, "bytes": sum(e["bytes"] for e in entries),
            "mismatched": [e["key"] for e in entries if not e["contacts_match"]]}
