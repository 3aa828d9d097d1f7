"""The hidden-effect cases of the independent-generator tests: what is hidden, what must be named.

Each case: the generator's ``Hidden`` fields, whether the log has lidar frames,
and the library names (with the parameter values that the truth corresponds to)
the finder must give (per-joint effects as ``<effect>@<joint>``); ``None`` names =
nothing may be named on those channels (out-of-library effects: flagged instead).
``supported`` is False where the finder cannot name the truth yet (none since session
12, which named the lidar latency as a time and the beam cone): such tests are strict
xfails, so they turn into failures to remove once it can.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Case:
    hidden: dict
    expect: dict | None  # effect name -> truth params (None: out of library)
    lidar: bool = False
    supported: bool = True
    channels: tuple[str, ...] = ()  # channels an out-of-library case must flag
    note: str = ""
    kw: dict = field(default_factory=dict)


DEG = math.pi / 180

CASES: dict[str, Case] = {
    "null": Case({}, {}),
    "battery_k_sag": Case({"battery": {"k_sag": 0.05}},
                          {"battery_sag": {"k_sag_scale": 0.05 / 0.0375}}),
    "battery_t_rec": Case({"battery": {"t_rec": 0.28}},
                          {"battery_recovery": {"t_rec_scale": 2.8}}),
    "battery_v_min": Case({"battery": {"v_min": 43.0}}, {"battery_floor": {"v_min_shift": 13}}),
    "battery_v_nom": Case({"battery": {"v_nom": 49.5}},
                          {"battery_nominal": {"v_nom_shift": -1.5}}),
    "torque_bias_all": Case({"drive": {"bias": {j: 1.0 for j in (
        "J00_HIP_PITCH_L", "J01_HIP_ROLL_L", "J02_HIP_YAW_L", "J03_KNEE_PITCH_L",
        "J04_ANKLE_PITCH_L", "J05_ANKLE_ROLL_L", "J06_HIP_PITCH_R", "J07_HIP_ROLL_R",
        "J08_HIP_YAW_R", "J09_KNEE_PITCH_R", "J10_ANKLE_PITCH_R", "J11_ANKLE_ROLL_R",
        "J12_WAIST_YAW", "J13_SHOULDER_PITCH_L", "J14_SHOULDER_ROLL_L", "J15_SHOULDER_YAW_L",
        "J16_ELBOW_PITCH_L", "J17_ELBOW_YAW_L", "J18_SHOULDER_PITCH_R", "J19_SHOULDER_ROLL_R",
        "J20_SHOULDER_YAW_R", "J21_ELBOW_PITCH_R", "J22_ELBOW_YAW_R", "J23_HEAD_YAW")}}},
        {"torque_bias": {"bias": 1.0}}),
    "knee_torque_scale": Case({"drive": {"scale": {"J03_KNEE_PITCH_L": 0.85}}},
                              {"torque_scale@J03_KNEE_PITCH_L": {"scale": 0.85}}),
    "hip_kp_scale": Case({"drive": {"kp_scale": {"J06_HIP_PITCH_R": 0.8}}},
                         {"pd_gain_mismatch@J06_HIP_PITCH_R": {"kp_scale": 0.8}}),
    "friction_two_joints": Case({"friction": {"J16_ELBOW_PITCH_L": (1.5, 0.3),
                                              "J03_KNEE_PITCH_L": (1.5, 0.3)}},
                                {"joint_friction@J16_ELBOW_PITCH_L": {"coulomb": 1.5,
                                                                      "viscous": 0.3},
                                 "joint_friction@J03_KNEE_PITCH_L": {"coulomb": 1.5,
                                                                     "viscous": 0.3}}),
    # 30 ms = 2 control steps less 2 physics substeps of 5 ms.
    "latency_30ms": Case({"drive": {"latency_s": 0.03}},
                         {"actuation_delay": {"steps": 2}, "actuation_delay_early": {"early": 2}}),
    "backlash": Case({"drive": {"backlash": {"J13_SHOULDER_PITCH_L": 0.02,
                                             "J18_SHOULDER_PITCH_R": 0.02,
                                             "J16_ELBOW_PITCH_L": 0.02,
                                             "J21_ELBOW_PITCH_R": 0.02}}},
                     None, channels=("actuator",)),
    "lidar_null": Case({}, {}, lidar=True),
    "lidar_range_bias": Case({"lidar": {"range_bias": 0.035}},
                             {"lidar_range_bias": {"bias": 0.035}}, lidar=True),
    "lidar_latency": Case({"lidar": {"latency_s": 0.165}}, {"lidar_latency": {"delay_s": 0.165}},
                          lidar=True),
    "lidar_mount": Case({"lidar": {"mount_rpy": (1.9 * DEG, 0.0, 0.0),
                                   "mount_xyz": (0.0, 0.019, 0.0)}},
                        {"lidar_mount_miscalibration": {"roll": 1.9 * DEG},
                         "lidar_mount_offset": {"y": 0.019}}, lidar=True),
    "lidar_beam_cone": Case({"lidar": {"cone_half_angle": 0.46 * DEG}},
                            {"lidar_beam_divergence": {"cone_scale": 0.46 / 0.3125}},
                            lidar=True),
    "battery_and_range_bias": Case({"battery": {"k_sag": 0.05}, "lidar": {"range_bias": 0.035}},
                                   {"battery_sag": {"k_sag_scale": 0.05 / 0.0375},
                                    "lidar_range_bias": {"bias": 0.035}}, lidar=True),
}
