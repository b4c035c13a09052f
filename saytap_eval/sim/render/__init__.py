"""Rendered clips of the closed loop: re-simulate a template, then draw it offscreen (issue 24).

``replay`` re-runs chosen templates with the same controller, seed and dynamics as the closed loop
and keeps the whole pose (qpos) of every control step; ``scene`` draws one pose with
``mujoco.Renderer`` (a tracking camera, a floor with a grid, feet coloured while in stance);
``video`` writes the frames (imageio: MP4 through imageio-ffmpeg's own ffmpeg binary, GIF and WebP
through Pillow); ``gl`` picks the OpenGL backend (``MUJOCO_GL``: egl, then osmesa; the
variable, when set, wins); ``clips`` renders many clips in worker processes.

Rendering always happens in a fresh worker process: ``MUJOCO_GL`` is read when mujoco is first
imported, and the physics has imported it long before. Rule: like the rest of sim (language,
registry, errors, paths; mujoco inside functions); nothing else in sim imports this package.
"""
