"""Render clips in worker processes: a clip is a window of control steps of one replayed rollout.

A worker is a fresh process (``python -m saytap_eval.sim.render.clips``) with ``MUJOCO_GL`` set
before mujoco is imported; each takes whole clips, so two workers render two clips at a time. A clip plays in real time at
``FPS`` frames a second (every second control step of the 50 Hz loop).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ

FPS = 25
STRIDE = CONTROL_HZ // FPS
CLIP_S = 4.0
SETTLE_S = 1.0


def clip_window(steps: int, fell: bool, clip_s: float = CLIP_S) -> tuple[int, int]:
    """(first, end) control steps of a clip: seconds 1 to 5 of a rollout that stood, or the
    ``clip_s`` seconds ending at the fall for one that fell (a clip of a fall shows the fall)."""
    n = int(round(clip_s * CONTROL_HZ))
    settle = int(round(SETTLE_S * CONTROL_HZ))
    if fell or steps <= settle + n:
        end = steps
        return max(0, end - n), end
    return settle, settle + n


@dataclass
class ClipJob:
    """One clip to draw: poses ``qpos`` (steps + 1, nq) and contacts ``realized`` (4, steps) of a
    replay, the window [first, end) of control steps, the file to write and, optionally, a PNG of
    the middle frame (the page's poster)."""

    qpos: np.ndarray
    realized: np.ndarray
    first: int
    end: int
    path: Path
    fps: int = FPS
    poster: Path | None = None


def frame_steps(first: int, end: int, stride: int = STRIDE) -> list[int]:
    """The control steps drawn, one per frame; the window's last step is always drawn."""
    ks = list(range(first, end, stride))
    if end - 1 not in ks and end > first:
        ks.append(end - 1)
    return ks


def draw(job: ClipJob, renderer) -> list[np.ndarray]:
    """The frames of ``job``: the pose after step k with the contacts of step k."""
    frames = []
    for k in frame_steps(job.first, job.end):
        frames.append(renderer.render(job.qpos[min(k + 1, len(job.qpos) - 1)], job.realized[:, k]))
    return frames


def _work(jobs: list[ClipJob]) -> list[dict]:
    """Draw and write ``jobs`` in this process (a worker: GL set up before mujoco was imported)."""
    from saytap_eval.sim.render.scene import FrameRenderer
    from saytap_eval.sim.render.video import write_video

    out = []
    with FrameRenderer() as renderer:
        for job in jobs:
            t0 = time.perf_counter()
            frames = draw(job, renderer)
            t1 = time.perf_counter()
            size = write_video(job.path, frames, job.fps)
            poster = None
            if job.poster is not None:
                from PIL import Image

                Image.fromarray(frames[len(frames) // 2]).save(job.poster, optimize=True)
                poster = str(job.poster)
            out.append({"path": str(job.path), "poster": poster, "frames": len(frames), "bytes": size,
                        "ms_per_frame": round(1000 * (t1 - t0) / max(1, len(frames)), 1),
                        "encode_s": round(time.perf_counter() - t1, 2)})
    return out


def _save(jobs: list[ClipJob], path: Path) -> None:
    arrays = {}
    for i, j in enumerate(jobs):
        arrays[f"qpos{i}"], arrays[f"realized{i}"] = j.qpos, j.realized
        arrays[f"meta{i}"] = np.array([j.first, j.end, j.fps])
        arrays[f"path{i}"] = np.array(str(j.path))
        arrays[f"poster{i}"] = np.array("" if j.poster is None else str(j.poster))
    np.savez(path, n=np.array(len(jobs)), **arrays)


def _load(path: Path) -> list[ClipJob]:
    with np.load(path, allow_pickle=False) as z:
        jobs = []
        for i in range(int(z["n"])):
            first, end, fps = (int(v) for v in z[f"meta{i}"])
            poster = str(z[f"poster{i}"])
            jobs.append(ClipJob(z[f"qpos{i}"], z[f"realized{i}"], first, end, Path(str(z[f"path{i}"])), fps,
                                Path(poster) if poster else None))
    return jobs


def render_jobs(jobs: list[ClipJob], backend: str, processes: int = 2, timeout_s: float = 1800.0) -> list[dict]:
    """Draw and write every job in ``processes`` worker processes; one result dict per job, in order
    (``path``, ``poster``, ``frames``, ``bytes``, ``ms_per_frame``, ``encode_s``).

    A worker is ``python -m saytap_eval.sim.render.clips JOBS RESULT`` with ``MUJOCO_GL`` in its
    environment: it needs nothing of the caller's ``__main__`` (unlike multiprocessing's spawn).

    Raises:
        RuntimeError: a worker failed (its last line of error).
    """
    from saytap_eval.sim.render.gl import worker_env

    if not jobs:
        return []
    n = max(1, min(processes, len(jobs)))
    order = sorted(range(len(jobs)), key=lambda i: -(jobs[i].end - jobs[i].first))
    groups: list[list[int]] = [[] for _ in range(n)]
    load = [0] * n
    for i in order:  # longest first onto the least loaded worker
        w = load.index(min(load))
        groups[w].append(i)
        load[w] += jobs[i].end - jobs[i].first
    env = worker_env(backend, dict(os.environ))
    results: list[dict | None] = [None] * len(jobs)
    with tempfile.TemporaryDirectory(prefix="saytap-clips-") as tmp:
        procs = []
        for w, group in enumerate(groups):
            src, dst = Path(tmp) / f"jobs{w}.npz", Path(tmp) / f"result{w}.json"
            _save([jobs[i] for i in group], src)
            err = open(Path(tmp) / f"err{w}.txt", "w+")
            procs.append((group, dst, err, subprocess.Popen(
                [sys.executable, "-m", "saytap_eval.sim.render.clips", str(src), str(dst)], env=env,
                stdout=subprocess.DEVNULL, stderr=err)))
        failed = []
        for group, dst, err, proc in procs:
            try:
                rc = proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                rc = proc.wait()
            err.seek(0)
            lines = [ln for ln in err.read().splitlines() if ln.strip()]
            err.close()
            if rc != 0 or not dst.exists():
                failed.append(lines[-1][:300] if lines else f"worker exit {rc}")
                continue
            for i, res in zip(group, json.loads(dst.read_text())):
                results[i] = res
        if failed:
            raise RuntimeError(f"a rendering worker failed: {failed[0]}")
    return [r for r in results if r is not None]


def main(argv: list[str] | None = None) -> int:
    src, dst = (argv if argv is not None else sys.argv[1:])[:2]
    Path(dst).write_text(json.dumps(_work(_load(Path(src)))))
    return 0


if __name__ == "__main__":
    sys.exit(main())


def render_rollout(template, policy, path: Path, seconds: float, seed: int = 0, dynamics=None) -> dict:
    """The whole rollout of one template as a video at ``path`` (``saytap-eval simulate --video``).

    Re-simulates with ``replay`` (the same rollout as ``sim.rollout.simulate`` for this seed and
    dynamics) and renders in one worker process. Returns the worker's result plus ``backend``,
    ``steps`` and ``status``.

    Raises:
        RuntimeError: no GL backend works (the message says which packages to install), or the worker failed.
    """
    from saytap_eval.sim.render.gl import choose_backend
    from saytap_eval.sim.render.replay import replay

    backend, note = choose_backend()
    if backend is None:
        raise RuntimeError(note)
    rp = replay([template], policy, seconds, seed=seed, dynamics=dynamics)[0]
    res = render_jobs([ClipJob(rp.qpos, rp.realized, 0, rp.steps, Path(path))], backend, processes=1)[0]
    return dict(res, backend=backend, steps=rp.steps, status=rp.status, realized=rp.realized)
