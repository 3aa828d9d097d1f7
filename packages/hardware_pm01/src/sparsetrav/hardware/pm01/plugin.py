"""Registers the PM-01 (robot model, scenes, actuator table) and its deploy transports
(``sim``: MuJoCo in-process, ``udp``: the wire protocol) with sparsetrav's plugin system."""

from __future__ import annotations

from sparsetrav.core.plugins import HardwareSpec, RobotSpec, hookimpl
from sparsetrav.hardware.pm01.actuation_params import pm01_actuation_config, pm01_joint_table
from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobotConfig
from sparsetrav.hardware.pm01.deploy.transport import SimTransport
from sparsetrav.hardware.pm01.deploy.udp import UdpConfig, UdpTransport
from sparsetrav.hardware.pm01.model import (
    JOINT_NAMES,
    PM01ModelConfig,
    build_pm01_spec,
    build_scene,
    export_hook,
)
from sparsetrav.hardware.pm01.model.naming import (
    CONTACT_SENSORS,
    FOOT_BODIES,
    HOOK_BODIES,
    IMU_SITE,
    LIDAR_SITE,
)
from sparsetrav.hardware.pm01.model.scenes import SCENE_KEYFRAMES

LIMBS = {
    "left_leg": tuple(JOINT_NAMES[0:6]),
    "right_leg": tuple(JOINT_NAMES[6:12]),
    "waist": (JOINT_NAMES[12],),
    "left_arm": tuple(JOINT_NAMES[13:18]),
    "right_arm": tuple(JOINT_NAMES[18:23]),
    "head": (JOINT_NAMES[23],),
}


def _export_artifacts(out_dir) -> dict:
    return {f"hook_plate_{kind}": path for kind, path in export_hook(out_dir).items()}


PM01 = RobotSpec(
    name="pm01",
    summary="EngineAI PM-01, 24 hinges, passive steel hook hands, head-mounted RoboSense E1R",
    config=PM01ModelConfig,
    factory=build_pm01_spec,
    joint_names=tuple(JOINT_NAMES),
    scene_keyframes=dict(SCENE_KEYFRAMES),
    build_scene=build_scene,
    joint_table=pm01_joint_table,
    actuation=pm01_actuation_config,
    export_artifacts=_export_artifacts,
    lidar_site=LIDAR_SITE,
    imu_site=IMU_SITE,
    contact_sensors=dict(CONTACT_SENSORS),
    hold_gains="stand",
    held_joints=("J23_HEAD_YAW",),  # the paper's 23 actions exclude head yaw
    torso_body="LINK_TORSO_YAW",
    hand_bodies=tuple(HOOK_BODIES.values()),
    foot_bodies=tuple(FOOT_BODIES.values()),
    limbs=LIMBS,
    arm_joints=LIMBS["left_arm"] + LIMBS["right_arm"],
)


@hookimpl
def register_robots() -> list[RobotSpec]:
    return [PM01]


TRANSPORTS = [
    HardwareSpec(name="sim", summary="deploy transport: the MuJoCo PM-01 in this process, "
                 "lock-step with the loop (robot spec + actuation pipeline + lidar sensor)",
                 config=SimRobotConfig, factory=SimTransport.from_config),
    HardwareSpec(name="udp", summary="deploy transport: the sparsetrav UDP protocol v1 to a "
                 "robot bridge or `sparsetrav deploy sim-robot` (docs/deploy_protocol.md)",
                 config=UdpConfig, factory=UdpTransport),
]


@hookimpl
def register_hardware() -> list[HardwareSpec]:
    return list(TRANSPORTS)
