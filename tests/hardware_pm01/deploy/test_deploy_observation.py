"""The deploy loop's observation equals the environment's, from the same robot state."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.policy import PolicyMetadata
from sparsetrav.core.policy.metadata import metadata_from_env
from sparsetrav.hardware.pm01.deploy.lidar_grid import GridSpec, LidarLayout, policy_grid
from sparsetrav.hardware.pm01.deploy.messages import RobotState
from sparsetrav.hardware.pm01.deploy.observation import ObservationBuilder


@pytest.fixture(scope="module")
def env():
    return make_env("traverse", 1, ["task.terrain_variants=1", "task.terrain_levels=1",
                                    "env.sim.nthread=1", "env.randomization.enabled=false"])


def _state(env) -> RobotState:
    b = env.backend
    return RobotState(
        seq=0, stamp_ns=0, q=env.actuated.q[0].numpy().copy(),
        qd=env.actuated.qd[0].numpy().copy(), tau=np.zeros(len(env.pipeline.joints.names)),
        imu_quat=b.qpos[0, 3:7].numpy().copy(), imu_gyro=b.qvel[0, 3:6].numpy().copy(),
        imu_acc=np.zeros(3), base_pos=b.qpos[0, :3].numpy().copy(),
        base_quat=b.qpos[0, 3:7].numpy().copy(), voltage=51.0)


def test_proprio_history_and_command_match_the_env_over_an_episode(env):
    meta = metadata_from_env(env, {"hidden_size": 8, "num_layers": 1})
    builder = ObservationBuilder(meta)
    goal = env.task.goal
    gen = torch.Generator().manual_seed(3)
    builder.restart(_state(env))
    worst, resets = 0.0, 0
    for step in range(30):
        builder.set_goal(goal.goal_xy[0].tolist())
        builder.trigger[0] = bool(goal.trigger[0])
        got = builder.observe(_state(env))
        obs = env.get_observations()
        want = torch.cat([obs["proprio"], obs["command"]], dim=1).numpy()
        worst = max(worst, float(np.abs(got - want).max()))
        action = 2.0 * torch.rand(1, env.num_actions, generator=gen) - 1.0
        if step == 20:
            env.task.give_trigger(torch.tensor([0]))  # the command's trigger bit flips too
        env.step(action)
        if bool(env.episode_length_buf[0] == 0):  # the env reset: the deploy loop restarts
            resets += 1
            builder.restart(_state(env))
        else:
            builder.set_last_action(action[0].clamp(-meta.action_clip, meta.action_clip).numpy())
    assert worst < 1e-5, worst
    assert resets < 30  # most steps compared a running episode


def test_driver_frame_through_policy_grid_equals_the_sensor_of_training(sim_robot):
    """A wide-gate decimated frame (what sim-robot sends) gated by the deploy code equals
    the training sensor's own gated, cropped (36, 35) grid of the same instant. The gate is
    widened to 10 m on both sides: hanging, nothing lies within 1.5 m in the field of view
    (the bar is above it), and the floor then supplies the valid returns."""
    from sparsetrav.core.plugins import get_registry

    sim_robot.reset()
    scan = sim_robot.take_scan()
    spec = get_registry().get("sensor", "e1r-clean")
    cfg = spec.default_config()
    scan_cfg = dataclasses.replace(cfg.scan, keep_top_elevations=35, range_gate=(0.3, 10.0))
    cfg = dataclasses.replace(cfg, scan=scan_cfg, control_rate=cfg.scan.refresh_rate)
    sensor = spec.build(cfg)(sim_robot.backend)
    want = sensor.update().data[0].numpy()
    grid = GridSpec((36, 35), tuple(cfg.scan.range_gate), cfg.scan.invalid_value)
    got = policy_grid(scan.points, LidarLayout(), grid)
    valid = want[..., 3] >= 0
    assert 20 < valid.sum() < valid.size  # floor returns, and sky
    np.testing.assert_array_equal(got[..., 3] >= 0, valid)
    np.testing.assert_allclose(got, want, atol=1e-5)


def test_policy_grid_takes_native_frames_and_gates_nan_and_range():
    layout, spec = LidarLayout(), GridSpec((36, 35), (0.3, 1.5), -1.0)
    native = np.full((144, 192, 3), np.nan, dtype=np.float32)
    native[2, 2 + 13 * 4] = (1.0, 0.0, 0.0)  # decimated node (0, 13) = policy node (0, 0)
    native[6, 190] = (0.0, 0.0, 0.2)  # node (1, 47): inside the crop, but under the gate
    native[10, 190] = (0.0, 3.0, 0.0)  # node (2, 47): beyond the gate
    native[0, 0] = (1.0, 0.0, 0.0)  # not a decimated node: never seen
    got = policy_grid(native, layout, spec)
    assert got.shape == (36, 35, 4)
    np.testing.assert_allclose(got[0, 0], [1.0, 0.0, 0.0, 1.0])
    assert (got[..., 3] >= 0).sum() == 1
    assert np.all(got[1, 34] == -1) and np.all(got[2, 34] == -1)
    with pytest.raises(ValueError, match="native"):
        policy_grid(np.zeros((10, 10, 3), np.float32), layout, spec)


def test_metadata_of_the_env_lists_the_deployable_command(env):
    meta = PolicyMetadata.from_dict(metadata_from_env(env, {"hidden_size": 8,
                                                            "num_layers": 1}).to_dict())
    assert [f["name"] for f in meta.observation["command"]] == ["goal_x", "goal_y", "trigger"]
