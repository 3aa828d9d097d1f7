"""The robot side of a deploy: joint order, gains, limits, lidar layout — and the metadata check.

:class:`DeployRobot` is read from the registered robot spec (the PM-01's joint
table with the ``policy`` gain profile, its held joints, its control rate and
its E1R layout). :func:`check_policy_fits_robot` compares an exported policy's
metadata with it and refuses, naming the field and the fix, anything that
would make the policy drive the robot differently from training: joint names
and order, driven vs held joints, PD gains, default pose (the proprio
observation is relative to it), control rate, observation layout and lidar
layout. (``check_compatible`` in core does the same against an env; unlike
it, gains are checked here: a real robot runs the gains it is given, so a
policy trained with other gains would be deployed off its training point.)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sparsetrav.core.actuation.target_filter import JointTargetFilter
from sparsetrav.core.plugins import Registry, get_registry
from sparsetrav.core.policy import MetadataError, PolicyMetadata, check_joint_order
from sparsetrav.core.policy.metadata import PROPRIO_FIELDS
from sparsetrav.core.policy.observation import check_command_layout
from sparsetrav.hardware.pm01.deploy.lidar_grid import GridSpec, LidarLayout, check_layout
from sparsetrav.hardware.pm01.deploy.messages import RobotInfo

GAIN_RTOL = 1e-6  # gains are copied numbers: any real difference is a different profile
POSE_ATOL = 1e-6  # rad


@dataclass(frozen=True)
class DeployRobot:
    """Joint facts of the robot being deployed to, each (J,) in ``joint_names`` order.

    Attributes:
        name: registered robot name.
        joint_names, held_joints: as in the robot spec.
        kp [N·m/rad], kd [N·m·s/rad]: the gains policies are trained with (``policy``).
        default_pos, pos_lower, pos_upper [rad]: default pose and hard joint range.
        soft_lower, soft_upper [rad]: the target filter's band (the actuation
            pipeline's ``JointTargetFilter``); every command stays inside it.
        control_rate_hz: policy rate (1 / (dt · substeps) of the robot's actuation).
        lidar: the mounted lidar's layout.
    """

    name: str
    joint_names: tuple[str, ...]
    held_joints: tuple[str, ...]
    kp: np.ndarray
    kd: np.ndarray
    default_pos: np.ndarray
    pos_lower: np.ndarray
    pos_upper: np.ndarray
    soft_lower: np.ndarray
    soft_upper: np.ndarray
    control_rate_hz: float
    lidar: LidarLayout = dataclasses.field(default_factory=LidarLayout)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    @property
    def action_joints(self) -> tuple[str, ...]:
        return tuple(n for n in self.joint_names if n not in self.held_joints)


def deploy_robot(name: str = "pm01", registry: Registry | None = None,
                 lidar: LidarLayout | None = None) -> DeployRobot:
    """The :class:`DeployRobot` of a registered robot (policy gain profile)."""
    spec = (registry or get_registry()).get("robot", name)
    table = spec.joint_table()
    act = spec.actuation()
    band = JointTargetFilter(act.target_filter, num_envs=1, joints=table)

    def arr(t) -> np.ndarray:
        return t.detach().cpu().numpy().astype(np.float64)

    return DeployRobot(name=name, joint_names=tuple(table.names),
                       held_joints=tuple(spec.held_joints), kp=arr(table.kp), kd=arr(table.kd),
                       default_pos=arr(table.default_pos), pos_lower=arr(table.pos_lower),
                       pos_upper=arr(table.pos_upper), soft_lower=arr(band.soft_lower),
                       soft_upper=arr(band.soft_upper), control_rate_hz=1.0 / act.control_dt,
                       lidar=lidar or LidarLayout())


def _first_mismatch(names, a, b, rtol: float, atol: float) -> str | None:
    bad = ~np.isclose(np.asarray(a, float), np.asarray(b, float), rtol=rtol, atol=atol)
    if not bad.any():
        return None
    i = int(np.flatnonzero(bad)[0])
    return f"{names[i]!r}: {a[i]} vs the robot's {b[i]} ({int(bad.sum())} joints differ)"


def check_policy_fits_robot(meta: PolicyMetadata, robot: DeployRobot) -> None:
    """Raise :class:`MetadataError` if ``meta``'s policy would not run ``robot`` as trained."""
    fix = f"export the policy from an env of robot {robot.name!r} with its policy gains"
    check_joint_order(meta, robot.joint_names, owner=f"robot {robot.name!r}", fix=fix)
    if tuple(meta.action_joints) != robot.action_joints:
        raise MetadataError(f"metadata.action_joints {list(meta.action_joints)} differ from "
                            f"robot {robot.name!r}'s driven joints {list(robot.action_joints)} "
                            f"(held: {list(robot.held_joints)}). {fix}")
    for field, theirs, ours, tol in (("kp", meta.kp, robot.kp, (GAIN_RTOL, 0.0)),
                                     ("kd", meta.kd, robot.kd, (GAIN_RTOL, 0.0)),
                                     ("default_pos", meta.default_pos, robot.default_pos,
                                      (0.0, POSE_ATOL))):
        where = _first_mismatch(meta.joint_names, theirs, ours, *tol)
        if where:
            raise MetadataError(f"metadata.{field} differs from robot {robot.name!r}'s at joint "
                                f"{where}; the policy was trained with other "
                                f"{'gains' if field != 'default_pos' else 'default pose'}. {fix}")
    if abs(meta.control_rate_hz - robot.control_rate_hz) > 1e-6:
        raise MetadataError(f"metadata.control_rate_hz={meta.control_rate_hz} but robot "
                            f"{robot.name!r} runs its policy at {robot.control_rate_hz} Hz. {fix}")
    _check_observation(meta)
    if meta.observation.get("lidar_group"):
        if meta.lidar is None:
            raise MetadataError("metadata.observation.lidar_group is set but metadata.lidar is "
                                "missing; re-export the policy")
        try:
            check_layout(robot.lidar, GridSpec.from_metadata(meta.lidar))
        except ValueError as exc:
            raise MetadataError(str(exc)) from exc
        if abs(float(meta.lidar["refresh_hz"]) - robot.lidar.refresh_hz) > 1e-9:
            raise MetadataError(f"metadata.lidar.refresh_hz={meta.lidar['refresh_hz']} but the "
                                f"robot's lidar runs at {robot.lidar.refresh_hz} Hz")


def _check_observation(meta: PolicyMetadata) -> None:
    obs, a = meta.observation, meta.num_actions
    frame = [(f["name"], int(f["size"])) for f in obs.get("proprio_frame", [])]
    want = list(zip(PROPRIO_FIELDS, (a, a, 3, 3, a), strict=True))
    if frame != want:
        raise MetadataError(f"metadata.observation.proprio_frame is {frame}; the deploy loop "
                            f"builds {want} (sparsetrav.core.env.proprio); re-export the policy")
    width = int(obs["groups"]["proprio"][0])
    if width != sum(s for _, s in want) * int(obs["history"]):
        raise MetadataError(f"metadata.observation.groups.proprio={width} is not "
                            f"{sum(s for _, s in want)} x history={obs['history']}")
    if obs.get("history_order", "oldest_first") != "oldest_first":
        raise MetadataError(f"metadata.observation.history_order={obs['history_order']!r}; the "
                            "deploy loop stacks frames oldest first")
    check_command_layout(obs.get("command", []))
    if tuple(obs["input_order"]) != ("proprio", "command"):
        raise MetadataError(f"metadata.observation.input_order={obs['input_order']}; the deploy "
                            "loop feeds ['proprio', 'command']")


def check_robot_info(info: RobotInfo, robot: DeployRobot) -> None:
    """Refuse a connected robot whose announced joint order is not the robot config's."""
    if tuple(info.joint_names) != robot.joint_names:
        pairs = zip(info.joint_names, robot.joint_names, strict=False)
        first = next((i for i, (x, y) in enumerate(pairs) if x != y),
                     min(len(info.joint_names), len(robot.joint_names)))
        got = info.joint_names[first] if first < len(info.joint_names) else "<none>"
        ours = robot.joint_names[first] if first < len(robot.joint_names) else "<none>"
        raise MetadataError(f"the connected robot {info.robot!r} orders its joints differently "
                            f"from robot config {robot.name!r} at index {first} ({got!r} vs "
                            f"{ours!r}); make its bridge send joints in the config's order")
    robot.lidar.shape_of(info.lidar_grid)  # raises on an unknown grid name
