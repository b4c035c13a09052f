"""The simulated Unitree A1's facts, in one place (reference sheet: ``shared/reference/unitree-a1-parameters.md``).

Joint and foot order inside the simulator and the policy is Menagerie's (FR, FL, RR, RL), three
joints per leg (hip abduction, thigh, calf). Templates arrive in SayTap order and are converted at
the simulator's boundary (``constants.saytap_to_menagerie``).
"""

from __future__ import annotations

import numpy as np

from saytap_eval.language.constants import CONTROL_HZ, MENAGERIE_FOOT_ORDER, WINDOW

LEGS = MENAGERIE_FOOT_ORDER
JOINTS_PER_LEG = ("hip", "thigh", "calf")
JOINT_NAMES = tuple(f"{leg}_{j}" for leg in LEGS for j in JOINTS_PER_LEG)
HIP_JOINTS = np.array([3 * k for k in range(len(LEGS))])
"""Hip-abduction entries of the 12-vector (r8 of App. B penalises their actions)."""

DEFAULT_POSE = (-0.1, 0.8, -1.5, 0.1, 0.8, -1.5, -0.1, 1.0, -1.5, 0.1, 1.0, -1.5)
"""legged_gym's A1 default joint pose (SayTap inherits it), Menagerie order."""

TORQUE_LIMIT = 33.5
"""N m on every joint (Menagerie's value)."""

FOOT_RADIUS = 0.02
"""m: the foot sphere (mjcf.py, Menagerie, the A1 URDF); a foot site's centre is this far above its sole."""

TOUCH_SITES = {"foot": ("calf", "sphere", [0.032, 0, 0], [0, 0, -0.2]),
               "thigh": ("thigh", "box", [0.035, 0.03, 0.115], [-0.01, 0, -0.1]),
               "calf": ("calf", "box", [0.025, 0.02, 0.08], [0.01, 0, -0.085])}
"""Touch-sensor sites per part: (body, shape, size, position). Sensor data: 4 feet, 4 thighs, 4 calves."""

PHYSICS_DT = 0.005
CONTROL_DT = 1.0 / CONTROL_HZ
SUBSTEPS = int(round(CONTROL_DT / PHYSICS_DT))

# Observation layout (65 values, the paper's; App. C): name -> (start, size).
OBS_LAYOUT = {"ang_vel": (0, 3), "gravity": (3, 3), "command": (6, 3), "joint_pos": (9, 12), "joint_vel": (21, 12),
              "last_action": (33, 12), "desired_contacts": (45, 4 * WINDOW)}
OBS_DIM = sum(n for _, n in OBS_LAYOUT.values())
ACT_DIM = len(JOINT_NAMES)
OBS_SCALES = {"ang_vel": 0.25, "command": 2.0, "joint_vel": 0.05, "critic_lin_vel": 2.0}
assert OBS_DIM == 65 and ACT_DIM == 12 and SUBSTEPS == 4
