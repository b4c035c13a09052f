"""Load the A1 model: the toolkit's own MJCF, or Menagerie's when ``MENAGERIE_ROOT`` is set."""

from __future__ import annotations

import os
from pathlib import Path

from .mjcf import ASSET, build_xml


def load_model(joint_damping: tuple[float, float, float] = (0.0, 0.0, 0.0), source: str = "builtin"):
    """An MjModel of the A1 on a floor.

    Args:
        joint_damping: passive damping (hip, thigh, calf); the committed file has zeros.
        source: ``builtin`` (the toolkit's MJCF) or ``menagerie`` (``$MENAGERIE_ROOT/unitree_a1/scene.xml``,
            for sim-to-sim checks; its actuators are Menagerie's own, so the trained policy's gains differ).
    """
    import mujoco

    if source == "menagerie":
        root = os.environ.get("MENAGERIE_ROOT")
        if not root:
            raise FileNotFoundError("source='menagerie' needs MENAGERIE_ROOT pointing at a folder with unitree_a1/")
        return mujoco.MjModel.from_xml_path(str(Path(root) / "unitree_a1" / "scene.xml"))
    if tuple(joint_damping) == (0.0, 0.0, 0.0):
        return mujoco.MjModel.from_xml_path(str(ASSET))
    return mujoco.MjModel.from_xml_string(build_xml(tuple(joint_damping)))
