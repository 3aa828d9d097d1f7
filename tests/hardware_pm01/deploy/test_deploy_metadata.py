"""The metadata check refuses a policy that would drive the robot differently from training."""

from __future__ import annotations

import dataclasses
import json
import shutil

import pytest
from click.testing import CliRunner

from sparsetrav.core.policy import MetadataError, PolicyMetadata
from sparsetrav.hardware.pm01.deploy.messages import RobotInfo
from sparsetrav.hardware.pm01.deploy.robot_config import (
    check_policy_fits_robot,
    check_robot_info,
)


@pytest.fixture(scope="module")
def meta(exported):
    return PolicyMetadata.read(exported)


def test_the_exported_student_fits_the_pm01(meta, robot):
    check_policy_fits_robot(meta, robot)


def test_reordered_joints_are_refused_naming_index_and_joints(meta, robot):
    names = list(meta.joint_names)
    names[13], names[18] = names[18], names[13]  # left and right shoulder pitch swapped
    bad = dataclasses.replace(meta, joint_names=tuple(names))
    with pytest.raises(MetadataError, match=r"joint_names.*index 13.*J18_SHOULDER_PITCH_R.*"
                                            r"J13_SHOULDER_PITCH_L"):
        check_policy_fits_robot(bad, robot)


@pytest.mark.parametrize(("field", "index", "value", "joint"),
                         [("kp", 3, 90.0, "J03_KNEE_PITCH_L"), ("kd", 22, 2.0, "J22_ELBOW_YAW_R"),
                          ("default_pos", 0, 0.1, "J00_HIP_PITCH_L")])
def test_different_gains_or_default_pose_are_refused(meta, robot, field, index, value, joint):
    values = list(getattr(meta, field))
    values[index] = value
    bad = dataclasses.replace(meta, **{field: tuple(values)})
    with pytest.raises(MetadataError, match=rf"metadata\.{field} .*{joint}.*{value}"):
        check_policy_fits_robot(bad, robot)


def test_other_layout_mismatches_are_refused(meta, robot):
    held = dataclasses.replace(meta, action_joints=meta.action_joints[:-1],
                               action_scale=meta.action_scale[:-1])
    with pytest.raises(MetadataError, match="action_joints"):
        check_policy_fits_robot(held, robot)
    rate = dataclasses.replace(meta, control_rate_hz=100.0)
    with pytest.raises(MetadataError, match=r"control_rate_hz=100\.0"):
        check_policy_fits_robot(rate, robot)
    grid = dataclasses.replace(meta, lidar={**meta.lidar, "grid_shape": [48, 36]})
    with pytest.raises(MetadataError, match=r"grid_shape=\[48, 36\]"):
        check_policy_fits_robot(grid, robot)
    lidar_rate = dataclasses.replace(meta, lidar={**meta.lidar, "refresh_hz": 20.0})
    with pytest.raises(MetadataError, match="refresh_hz"):
        check_policy_fits_robot(lidar_rate, robot)
    cmd = dataclasses.replace(meta, observation={**meta.observation,
                                                 "command": [{"name": "heading", "size": 1}]})
    with pytest.raises(MetadataError, match="heading"):
        check_policy_fits_robot(cmd, robot)


def test_a_robot_announcing_another_joint_order_is_refused(robot):
    names = list(robot.joint_names)
    names[0], names[6] = names[6], names[0]
    with pytest.raises(MetadataError, match=r"index 0.*J06_HIP_PITCH_R"):
        check_robot_info(RobotInfo("pm01", tuple(names)), robot)
    check_robot_info(RobotInfo("pm01", robot.joint_names), robot)


def test_the_cli_refuses_a_mismatched_policy_before_connecting(exported, tmp_path):
    from sparsetrav.cli.deploy_cmd import deploy

    bad = tmp_path / "bad"
    bad.mkdir()
    data = json.loads((exported / "metadata.json").read_text())
    data["kp"][0] = 55.0
    (bad / "metadata.json").write_text(json.dumps(data))
    for path in exported.iterdir():
        if path.name != "metadata.json":
            shutil.copy(path, bad / path.name)
    # udp to a port nobody serves: the refusal must come first, not a connect timeout.
    result = CliRunner().invoke(deploy, [str(bad), "--transport", "udp", "--port", "9",
                                         "--no-stdin", "--out", str(tmp_path / "log")])
    assert result.exit_code != 0
    assert "metadata.kp differs" in result.output and "J00_HIP_PITCH_L" in result.output


def test_transports_are_registered_through_register_hardware():
    from sparsetrav.core.plugins import get_registry
    from sparsetrav.hardware.pm01.deploy.transport import Transport
    from sparsetrav.hardware.pm01.deploy.udp import UdpConfig

    registry = get_registry()
    assert {"sim", "udp"} <= set(registry.names("hardware"))
    udp = registry.get("hardware", "udp").build(UdpConfig(bind_host="127.0.0.1"))
    try:
        assert isinstance(udp, Transport) and udp.stats()["commands_sent"] == 0
    finally:
        udp.close()
