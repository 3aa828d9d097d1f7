"""The test stand: the robot with its floating base welded in the air (legs and arms free).

System identification on a stand is the usual practice (and what the synthetic
logs use): with a fixed base the joint states alone define the state, so the
dynamics channel can roll windows out from measured states without a base
estimate. The stand scene's MJCF is what a synthetic log carries in
``/sparsetrav/scene``.
"""

from __future__ import annotations

import mujoco

STAND_HEIGHT = 1.3
"""Base height above the origin, m (feet clear of everything)."""


def build_stand_spec(robot) -> mujoco.MjSpec:
    """``robot`` (a RobotSpec) as an MjSpec without its free joint, base at STAND_HEIGHT."""
    spec = robot.factory(robot.default_config())
    base = spec.worldbody.first_body()
    for joint in list(base.joints):
        if joint.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(joint)
    base.pos = [0.0, 0.0, STAND_HEIGHT]
    for key in list(spec.keys):
        spec.delete(key)  # keyframes carry the free joint's qpos
    return spec


def stand_xml(robot) -> str:
    return build_stand_spec(robot).to_xml()
