"""Which OpenGL backend renders offscreen: ``MUJOCO_GL`` when set, else the first of egl, osmesa that works.

Each candidate is tried in a short subprocess (mujoco reads ``MUJOCO_GL`` once, at import), so a
backend that crashes or is missing costs about a second and no more. Debian 12 packages:
``libegl1 libgl1 libgles2 libegl-mesa0 libgl1-mesa-dri`` (EGL, Mesa's llvmpipe on the CPU) and
``libosmesa6`` (OSMesa); PyOpenGL comes with mujoco.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys

CANDIDATES = ("egl", "osmesa")

_PROBE = """
import mujoco
m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom type="sphere" size="0.1"/></worldbody></mujoco>')
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
r = mujoco.Renderer(m, 32, 32)
r.update_scene(d)
px = r.render()
r.close()
assert px.shape == (32, 32, 3)
"""


def probe(backend: str, timeout_s: float = 60.0) -> str | None:
    """None when ``backend`` renders a frame in a subprocess, else the last line of its error."""
    env = dict(os.environ, MUJOCO_GL=backend)
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True,
                              timeout=timeout_s)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"{type(exc).__name__}: {exc}"
    if proc.returncode == 0:
        return None
    lines = [ln for ln in (proc.stderr or proc.stdout).strip().splitlines() if ln.strip()]
    return lines[-1][:300] if lines else f"exit {proc.returncode}"


@functools.cache
def choose_backend() -> tuple[str | None, str]:
    """(backend, note): the backend to render with, or None and one line saying why none works."""
    forced = os.environ.get("MUJOCO_GL", "").strip().lower()
    tried = (forced,) if forced else CANDIDATES
    errors = []
    for backend in tried:
        err = probe(backend)
        if err is None:
            return backend, f"MUJOCO_GL={backend}" + (" (set by the caller)" if forced else " (chosen automatically)")
        errors.append(f"{backend}: {err}")
    hint = ("install the Debian packages libegl1 libgl1 libgles2 libegl-mesa0 libgl1-mesa-dri (EGL) or "
            "libosmesa6 (OSMesa)")
    return None, f"no OpenGL backend for offscreen rendering ({'; '.join(errors)}); {hint}"


def worker_env(backend: str, env=None):
    """Set up ``env`` (default this process's environment, before mujoco is imported) for ``backend``;
    returns it. One llvmpipe thread: the workers run side by side (measured 25 ms per 320 x 240
    frame with one thread or two, on 2 busy cores)."""
    env = os.environ if env is None else env
    env["MUJOCO_GL"] = backend
    env.setdefault("LP_NUM_THREADS", "1")
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    return env
