"""Draw one pose of the A1: a tracking camera, a floor with a 0.25 m grid, feet coloured while in stance.

The picture comes from a copy of the simulated model made for drawing only (MjSpec): the same bodies
and joints, so a qpos of the simulation is a qpos here, with a gridded floor, a sky, visible
collision shapes and larger foot spheres. No physics runs on it (``mj_kinematics`` only).
Shadows and reflections are off: with Mesa's llvmpipe they cost about 110 ms a frame against 25.
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import MENAGERIE_FOOT_ORDER, SAYTAP_FOOT_ORDER
from saytap_eval.sim.mjcf import ASSET

WIDTH, HEIGHT = 320, 240
STANCE_RGBA = (0.85, 0.15, 0.1, 1.0)  # a foot on the ground: red
SWING_RGBA = (0.95, 0.95, 0.95, 1.0)  # a foot in the air: white
BODY_RGBA = (0.25, 0.3, 0.38, 1.0)
GRID_M = 0.25  # one floor square


def render_model():
    """The drawing copy of the A1 model (see the module docstring)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(ASSET))
    spec.visual.global_.offwidth = max(WIDTH, 640)
    spec.visual.global_.offheight = max(HEIGHT, 480)
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
                     rgb1=[0.82, 0.84, 0.86], rgb2=[0.72, 0.75, 0.78], mark=mujoco.mjtMark.mjMARK_EDGE,
                     markrgb=[0.3, 0.3, 0.35], width=256, height=256)
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.75, 0.85, 0.95], rgb2=[1, 1, 1],
                     width=64, height=64)
    mat = spec.add_material(name="grid")
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    mat.texuniform = True
    mat.texrepeat = [1.0 / (2 * GRID_M), 1.0 / (2 * GRID_M)]  # a checker texture is 2 x 2 squares
    for g in spec.geoms:
        if g.name == "floor":
            g.material = "grid"
            g.rgba = [1, 1, 1, 1]
            g.size = [0, 0, 0.05]
        else:
            g.group = 0
            g.rgba = list(BODY_RGBA)
        if g.name.endswith("_foot"):
            g.size = [0.03, 0, 0]
    return spec.compile()


class FrameRenderer:
    """Draws poses of the A1 (needs a GL context: ``MUJOCO_GL`` set before mujoco is imported)."""

    def __init__(self, width: int = WIDTH, height: int = HEIGHT):
        import mujoco

        self._mj = mujoco
        self.model = render_model()
        self.data = mujoco.MjData(self.model)
        self.renderer = mujoco.Renderer(self.model, height, width)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = 1.6
        self.camera.azimuth = 115.0  # from the robot's left and a little ahead
        self.camera.elevation = -18.0
        names = [self.model.geom(i).name for i in range(self.model.ngeom)]
        # foot geoms in SayTap order FL, FR, RL, RR (the contact rows' order)
        by_leg = {leg: names.index(f"{leg}_foot") for leg in MENAGERIE_FOOT_ORDER}
        self.feet = [by_leg[leg] for leg in SAYTAP_FOOT_ORDER]
        self.option = mujoco.MjvOption()
        self._lookat = None

    def render(self, qpos: np.ndarray, stance: np.ndarray | None = None, follow: bool = True) -> np.ndarray:
        """One (height, width, 3) uint8 frame of pose ``qpos``; ``stance`` (4,) in SayTap order colours the feet.

        The camera follows the trunk along the ground (x, y) at a fixed height, so the grid slides
        past at the robot's speed; ``follow=False`` keeps the last look-at point.
        """
        mj = self._mj
        self.data.qpos[:] = qpos
        mj.mj_kinematics(self.model, self.data)
        for j, g in enumerate(self.feet):
            on = stance is not None and bool(stance[j])
            self.model.geom_rgba[g] = STANCE_RGBA if on else SWING_RGBA
        if follow or self._lookat is None:
            x, y = (float(v) for v in qpos[0:2])
            if not (np.isfinite(x) and np.isfinite(y)):
                x, y = (0.0, 0.0) if self._lookat is None else self._lookat
            self._lookat = (x, y)
        self.camera.lookat[:] = [self._lookat[0], self._lookat[1], 0.22]
        self.renderer.update_scene(self.data, camera=self.camera, scene_option=self.option)
        self.renderer.scene.flags[mj.mjtRndFlag.mjRND_SHADOW] = False
        self.renderer.scene.flags[mj.mjtRndFlag.mjRND_REFLECTION] = False
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
