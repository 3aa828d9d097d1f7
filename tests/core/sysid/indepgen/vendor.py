"""PM-01 vendor facts the generator uses (from the vendor's example settings and datasheet).

Joint order per limb: left leg, right leg (hip pitch, hip roll, hip yaw, knee,
ankle pitch, ankle roll), waist yaw, left arm, right arm (shoulder pitch, roll,
yaw, elbow pitch, elbow yaw), head yaw. Stand gains are the vendor's PD stand
example (kp, kd per limb); actuator classes: high torque 164 N·m / 26.3 rad/s,
low torque 61 N·m / 35.2 rad/s.
"""

from __future__ import annotations

import numpy as np

JOINTS = (
    "J00_HIP_PITCH_L", "J01_HIP_ROLL_L", "J02_HIP_YAW_L", "J03_KNEE_PITCH_L",
    "J04_ANKLE_PITCH_L", "J05_ANKLE_ROLL_L", "J06_HIP_PITCH_R", "J07_HIP_ROLL_R",
    "J08_HIP_YAW_R", "J09_KNEE_PITCH_R", "J10_ANKLE_PITCH_R", "J11_ANKLE_ROLL_R",
    "J12_WAIST_YAW", "J13_SHOULDER_PITCH_L", "J14_SHOULDER_ROLL_L", "J15_SHOULDER_YAW_L",
    "J16_ELBOW_PITCH_L", "J17_ELBOW_YAW_L", "J18_SHOULDER_PITCH_R", "J19_SHOULDER_ROLL_R",
    "J20_SHOULDER_YAW_R", "J21_ELBOW_PITCH_R", "J22_ELBOW_YAW_R", "J23_HEAD_YAW",
)

_LEG_KP, _LEG_KD = [200, 200, 380, 450, 400, 200], [5, 5, 5, 5, 2, 2]
KP = np.array(_LEG_KP * 2 + [200] + [250] * 10 + [100], dtype=float)
KD = np.array(_LEG_KD * 2 + [1] + [1] * 10 + [1], dtype=float)

_LEG_Q = [-0.06, 0.0, 0.0, 0.12, -0.06, 0.0]
DEFAULT_Q = np.array(_LEG_Q * 2 + [0.0] + [0.0, 0.15, 0.0, -0.25, 0.0]
                     + [0.0, -0.15, 0.0, -0.25, 0.0] + [0.0])

_HIGH = {"J00", "J01", "J03", "J06", "J07", "J09"}
HIGH_TORQUE = np.array([n[:3] in _HIGH for n in JOINTS])
EFFORT = np.where(HIGH_TORQUE, 164.0, 61.0)
NO_LOAD_SPEED = np.where(HIGH_TORQUE, 26.3, 35.2)

LIMBS = {"left_leg": range(0, 6), "right_leg": range(6, 12), "waist": range(12, 13),
         "left_arm": range(13, 18), "right_arm": range(18, 23), "head": range(23, 24)}

CONTROL_DT = 0.02
SUBSTEPS = 4
PHYSICS_DT = CONTROL_DT / SUBSTEPS
