"""PM-01 vendor facts the generator uses, read from the hardware package's data file.

``sparsetrav/hardware/pm01/data/pm01.json`` is the robot's transcription of the
vendor's files (example settings and datasheet), the file the robot plugin reads
too; the generator parses it here with its own code (no finder or robot-plugin
code). Joint order per limb: left leg, right leg (hip pitch, hip roll, hip yaw,
knee, ankle pitch, ankle roll), waist yaw, left arm, right arm (shoulder pitch,
roll, yaw, elbow pitch, elbow yaw), head yaw. Stand gains are the vendor's PD
stand example (``S4_pd_stand_kp`` / ``_kd``, per limb), the default pose its RL
walking default (``S4_rl_walking_default_joint_q``); actuator classes
(``actuator_classes``): high torque 164 N·m / 26.3 rad/s, low torque 61 N·m /
35.2 rad/s.
"""

from __future__ import annotations

import json
from importlib import resources

import numpy as np

JOINTS = (
    "J00_HIP_PITCH_L", "J01_HIP_ROLL_L", "J02_HIP_YAW_L", "J03_KNEE_PITCH_L",
    "J04_ANKLE_PITCH_L", "J05_ANKLE_ROLL_L", "J06_HIP_PITCH_R", "J07_HIP_ROLL_R",
    "J08_HIP_YAW_R", "J09_KNEE_PITCH_R", "J10_ANKLE_PITCH_R", "J11_ANKLE_ROLL_R",
    "J12_WAIST_YAW", "J13_SHOULDER_PITCH_L", "J14_SHOULDER_ROLL_L", "J15_SHOULDER_YAW_L",
    "J16_ELBOW_PITCH_L", "J17_ELBOW_YAW_L", "J18_SHOULDER_PITCH_R", "J19_SHOULDER_ROLL_R",
    "J20_SHOULDER_YAW_R", "J21_ELBOW_PITCH_R", "J22_ELBOW_YAW_R", "J23_HEAD_YAW",
)

_FACTS = json.loads(resources.files("sparsetrav.hardware.pm01").joinpath(
    "data", "pm01.json").read_text(encoding="utf-8"))
_CONTROL = _FACTS["control_reference"]


def _by_limb(groups: dict, arms: tuple[str, str] = ("arm", "arm")) -> np.ndarray:
    """Per-limb lists (leg for both legs; ``arms``: the left and right arm keys) in
    JOINTS order."""
    leg = groups["leg"]
    values = [*leg, *leg, *groups["waist"], *groups[arms[0]], *groups[arms[1]],
              *groups["head"]]
    assert len(values) == len(JOINTS), len(values)
    return np.array(values, dtype=float)


KP = _by_limb(_CONTROL["S4_pd_stand_kp"])
KD = _by_limb(_CONTROL["S4_pd_stand_kd"])
DEFAULT_Q = _by_limb(_CONTROL["S4_rl_walking_default_joint_q"], ("left_arm", "right_arm"))

_CLASSES = _FACTS["actuator_classes"]
_HIGH = set(_CLASSES["high_torque"]["joints"])
HIGH_TORQUE = np.array([n[:3] in _HIGH for n in JOINTS])
EFFORT = np.where(HIGH_TORQUE, float(_CLASSES["high_torque"]["effort_Nm"]),
                  float(_CLASSES["low_torque"]["effort_Nm"]))
NO_LOAD_SPEED = np.where(HIGH_TORQUE, float(_CLASSES["high_torque"]["velocity_rad_s"]),
                         float(_CLASSES["low_torque"]["velocity_rad_s"]))

LIMBS = {"left_leg": range(0, 6), "right_leg": range(6, 12), "waist": range(12, 13),
         "left_arm": range(13, 18), "right_arm": range(18, 23), "head": range(23, 24)}

CONTROL_DT = 0.02
SUBSTEPS = 4
PHYSICS_DT = CONTROL_DT / SUBSTEPS
