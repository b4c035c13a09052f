"""Load the A1 model: the toolkit's own MJCF, or Menagerie's when ``MENAGERIE_ROOT`` is set.

Menagerie's ``unitree_a1`` (for sim-to-sim checks) is adapted with MjSpec to what the controller
expects: SayTap's servo gains and torque limit, the cheap solver settings, and the same touch
sensors (foot, thigh, calf, in Menagerie leg order) as the toolkit's own model.
"""

from __future__ import annotations

import os
from pathlib import Path

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER
from saytap_eval.sim.a1 import TORQUE_LIMIT, TOUCH_SITES
from saytap_eval.sim.mjcf import ASSET, build_xml

SITES = TOUCH_SITES


def adapt_spec(spec, kp: float = 20.0, kd: float = 0.5):
    """Give an A1 MjSpec (Menagerie naming: ``FR_thigh``, ``FR_calf``, ...) the toolkit's sensors and servos."""
    import mujoco

    spec.option.timestep = 0.005
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.option.impratio = 1.0
    for s in list(spec.sensors):
        spec.delete(s)
    kinds = {"sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "box": mujoco.mjtGeom.mjGEOM_BOX}
    for part, (body, kind, size, pos) in SITES.items():
        for leg in MENAGERIE_FOOT_ORDER:
            name = f"{leg}_{part}_site"
            if spec.site(name) is None:
                spec.body(f"{leg}_{body}").add_site(name=name, type=kinds[kind], size=size, pos=pos)
    for part in SITES:
        for leg in MENAGERIE_FOOT_ORDER:
            spec.add_sensor(name=f"{leg}_{part}_touch", type=mujoco.mjtSensor.mjSENS_TOUCH,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{leg}_{part}_site")
    for act in spec.actuators:
        act.gainprm[0] = kp
        act.biasprm[0:3] = [0.0, -kp, -kd]
        act.forcerange = [-TORQUE_LIMIT, TORQUE_LIMIT]
        act.forcelimited = 1
    return spec


def load_model(joint_damping: tuple[float, float, float] = (0.0, 0.0, 0.0), source: str = "builtin"):
    """An MjModel of the A1 on a floor.

    Args:
        joint_damping: passive damping (hip, thigh, calf) of the built-in model; the committed file has zeros.
        source: ``builtin`` (the toolkit's MJCF) or ``menagerie`` (``$MENAGERIE_ROOT/unitree_a1/scene.xml``,
            adapted by ``adapt_spec``), for sim-to-sim checks.
    """
    import mujoco

    if source == "menagerie":
        root = os.environ.get("MENAGERIE_ROOT")
        if not root:
            raise FileNotFoundError("source='menagerie' needs MENAGERIE_ROOT pointing at a folder with unitree_a1/")
        spec = mujoco.MjSpec.from_file(str(Path(root) / "unitree_a1" / "scene.xml"))
        return adapt_spec(spec).compile()
    if source != "builtin":
        raise ValueError(f"unknown model source {source!r}; use builtin or menagerie")
    if tuple(joint_damping) == (0.0, 0.0, 0.0):
        return mujoco.MjModel.from_xml_path(str(ASSET))
    return mujoco.MjModel.from_xml_string(build_xml(tuple(joint_damping)))
