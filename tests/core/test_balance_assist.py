"""The fading upright wrench of standing tasks: closed forms, the fade, and that it holds
up a robot that falls without it (``sparsetrav.core.env.balance_assist``)."""

import math

import pytest
import torch

from sparsetrav.core.env.balance_assist import BalanceAssist, BalanceAssistConfig
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.evaluate.profile import ValidationProfile


def _pitch_quat(theta: float) -> torch.Tensor:
    return torch.tensor([[math.cos(theta / 2), 0.0, math.sin(theta / 2), 0.0]],
                        dtype=torch.float64)


def test_couple_turns_the_base_upright_and_damps_roll_pitch_only():
    cfg = BalanceAssistConfig(enabled=True, stiffness=400.0, damping=60.0)
    assist = BalanceAssist(cfg, base_body=1, foot_bodies=torch.tensor([2, 3]))
    theta = 0.2  # base pitched forward about +y
    omega_world = torch.tensor([[0.3, -0.5, 0.7]], dtype=torch.float64)
    # The same rate in the body frame: rotate by the inverse pitch.
    c, s = math.cos(theta), math.sin(theta)
    rot = torch.tensor([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=torch.float64)
    omega_body = omega_world @ rot  # R^T ω as a row vector
    tau = assist.torque(_pitch_quat(theta), omega_body, torch.zeros(1, dtype=torch.float64))
    # z_base = (sin θ, 0, cos θ); z_base × ẑ = (0, -sin θ, 0): a couple about -y.
    expected = torch.tensor([[-60.0 * 0.3, -400.0 * s + 60.0 * 0.5, 0.0]], dtype=torch.float64)
    torch.testing.assert_close(tau, expected)


def test_horizontal_spring_pulls_the_base_over_the_feet():
    cfg = BalanceAssistConfig(enabled=True, position_stiffness=1000.0, position_damping=150.0)
    assist = BalanceAssist(cfg, base_body=1, foot_bodies=torch.tensor([2, 3]))
    base = torch.tensor([[0.10, -0.02, 0.8]], dtype=torch.float64)
    feet = torch.tensor([[[0.0, 0.1, 0.05], [0.04, -0.1, 0.05]]], dtype=torch.float64)
    vel = torch.tensor([[0.5, 0.0, 1.0]], dtype=torch.float64)
    feet_vel = torch.tensor([[[0.2, 0.0, 0.0], [0.4, 0.2, 0.0]]], dtype=torch.float64)
    f = assist.force(base, vel, feet, feet_vel, torch.zeros(1, dtype=torch.float64))
    expected = torch.tensor([[-1000 * 0.08 - 150 * 0.2, -1000 * -0.02 - 150 * -0.1, 0.0]],
                            dtype=torch.float64)
    torch.testing.assert_close(f, expected)  # no vertical force: jumping is the policy's


def test_assist_fades_linearly_with_the_level_and_is_off_when_disabled():
    levels = torch.tensor([0.0, 0.25, 0.5, 0.8], dtype=torch.float64)
    on = BalanceAssist(BalanceAssistConfig(enabled=True, fade_level=0.5), 1, torch.tensor([2]))
    torch.testing.assert_close(on.scale(levels), torch.tensor([1.0, 0.5, 0.0, 0.0],
                                                              dtype=torch.float64))
    off = BalanceAssist(BalanceAssistConfig(enabled=False), 1, torch.tensor([2]))
    assert off.scale(levels).abs().sum() == 0


@pytest.mark.parametrize("field,value", [("fade_level", 0.0), ("stiffness", -1.0),
                                         ("position_damping", -5.0)])
def test_bad_assist_config_names_the_field(field, value):
    with pytest.raises(ValueError, match=f"balance_assist.{field}"):
        BalanceAssistConfig(**{field: value})


def test_evaluation_runs_without_assist():
    cfg = ValidationProfile().env_config(4)
    assert not cfg.curriculum.enabled  # levels 1: the assist is zero at any fade_level


def _falls(level: float) -> int:
    env = make_env("jump_up", 8, ["env.sim.nthread=1", "env.randomization.enabled=false",
                                  f"env.curriculum.initial_level={level}", "task.lidar=false"])
    falls = 0
    for _ in range(150):  # 3 s at 50 Hz
        _, _, done, extras = env.step(torch.zeros(env.num_envs, env.num_actions))
        falls += int(float(extras["log"].get("Episode_Termination/fell", 0.0)) * int(done.sum()))
    return falls


def test_full_assist_holds_up_the_robot_that_falls_without_it():
    # At the policy gains (ankle kp 30) the zero-action stance is open-loop unstable
    # (module docstring): unassisted (level >= fade_level) envs fall within 3 s.
    assert _falls(1.0) >= 1
    assert _falls(0.0) == 0


def test_apply_writes_the_base_wrench_only_and_keeps_the_torso_disturbance():
    env = make_env("ducking", 2, ["env.sim.nthread=1", "task.lidar=false"])
    b, base, torso = env.backend, env.ids.base, env.ids.torso
    assert env.assist.cfg.enabled and torso != base
    b.xfrc_applied[:, torso] = torch.arange(1.0, 7.0, dtype=torch.float64)  # a DR wrench
    before = b.xfrc_applied.clone()
    env.assist.apply(env)
    after = b.xfrc_applied
    others = torch.ones(after.shape[1], dtype=torch.bool)
    others[base] = False
    assert torch.equal(after[:, others], before[:, others])  # the torso's wrench survives
    # MuJoCo's layout (force, torque): the spring is horizontal and the couple has no yaw.
    assert after[:, base].abs().max() > 10.0
    assert torch.equal(after[:, base, 2], torch.zeros(2, dtype=torch.float64))
    assert after[:, base, 5].abs().max() < 1e-9


def test_a_reset_env_starts_with_no_body_velocity_from_its_last_episode():
    """The assist's foot damping reads ``body_lin_vel`` before the first step of an
    episode: a reset env must not carry the finite difference of the last one."""
    env = make_env("ducking", 2, ["env.sim.nthread=1", "task.lidar=false"])
    for _ in range(3):
        env.step(0.5 * torch.ones(2, env.num_actions, dtype=torch.float64))
    assert env.body_lin_vel[1].abs().max() > 1e-3  # the robot moved
    env._reset(torch.tensor([1]))
    assert torch.equal(env.body_lin_vel[1], torch.zeros_like(env.body_lin_vel[1]))
    assert env.body_lin_vel[0].abs().max() > 1e-3  # the other env keeps its motion
