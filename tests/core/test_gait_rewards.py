"""The gait-shaping term functions (core.env.gait_rewards) against closed forms on
synthetic states: a small fake TermEnv (only the fields the terms read)."""

from __future__ import annotations

import math
import types

import pytest
import torch

from sparsetrav.core.env import gait_rewards as g

F64 = torch.float64
DT = 0.02
FEET = torch.tensor([1, 2])  # bodies 1 and 2 of 3 are the feet
LOAD = 200.0  # [N] a standing foot's contact force


class _Task:
    name = "fake"

    def __init__(self):
        self.air_time_state = g.AirTimeState()


def _env(n: int = 2, task=None, force=None, vel=None, quat=None, pos=None):
    """A fake TermEnv of ``n`` envs, 3 bodies (0 world, 1-2 feet, torso 0)."""
    quat = torch.tensor([[1.0, 0, 0, 0]] * n, dtype=F64) if quat is None else quat
    return types.SimpleNamespace(
        task=task or _Task(), num_envs=n, dt=DT,
        body_contact_force=torch.full((n, 3), LOAD, dtype=F64) if force is None else force,
        body_lin_vel=torch.zeros(n, 3, 3, dtype=F64) if vel is None else vel,
        base_quat=quat, base_pos=torch.zeros(n, 3, dtype=F64) if pos is None else pos,
        backend=types.SimpleNamespace(xquat=quat[:, None].expand(n, 3, 4)),
        ids=types.SimpleNamespace(foot_bodies=FEET, torso=0),
        episode_length_buf=torch.full((n,), 5, dtype=torch.long))


def _step(env, left_loaded: bool, **params) -> torch.Tensor:
    """One step of feet_air_time with the left foot (env 0 and 1 alike) loaded or not."""
    env.body_contact_force[:, 1] = LOAD if left_loaded else 0.0
    env.episode_length_buf += 1
    return g.feet_air_time(env, **params)


@pytest.mark.parametrize("k", [1, 7, 30])
def test_air_time_pays_k_dt_minus_threshold_once_at_touchdown(k):
    env, threshold = _env(), 0.5
    assert torch.all(_step(env, True, threshold=threshold) == 0.0)  # standing: nothing
    for _ in range(k):  # airborne: nothing paid
        assert torch.all(_step(env, False, threshold=threshold) == 0.0)
    paid = _step(env, True, threshold=threshold)
    assert torch.allclose(paid, torch.full((2,), k * DT - threshold, dtype=F64))
    assert torch.all(_step(env, True, threshold=threshold) == 0.0)  # once only
    assert torch.all(env.task.air_time_state.air_time == 0.0)


def test_air_time_pays_nothing_where_not_moving():
    env = _env()
    moving = lambda e: torch.tensor([True, False])  # noqa: E731 - the task's predicate
    _step(env, True, moving=moving)
    for _ in range(40):
        _step(env, False, moving=moving)
    paid = _step(env, True, moving=moving)
    assert paid[0] == pytest.approx(40 * DT - 0.5) and paid[1] == 0.0


def test_air_time_counter_restarts_on_the_first_step_of_an_episode():
    env = _env()
    for _ in range(10):
        _step(env, False)
    assert torch.allclose(env.task.air_time_state.air_time[:, 0],
                          torch.full((2,), 10 * DT, dtype=F64))
    env.episode_length_buf[0] = 0  # env 0 was reset: its next step is its first
    _step(env, False)
    state = env.task.air_time_state.air_time
    assert state[0, 0] == pytest.approx(DT) and state[1, 0] == pytest.approx(11 * DT)
    paid = _step(env, True)
    assert paid[0] == pytest.approx(DT - 0.5) and paid[1] == pytest.approx(11 * DT - 0.5)
    env.task.air_time_state.reset(torch.tensor([1]))  # the explicit hook clears too
    assert torch.all(state[1] == 0.0)


def test_air_time_needs_the_state_on_the_task():
    env = _env(task=types.SimpleNamespace(name="bare"))
    with pytest.raises(ValueError, match="air_time_state"):
        g.feet_air_time(env)


def test_state_is_none_until_the_term_runs():
    assert g.AirTimeState().air_time is None


def test_slip_is_the_loaded_feet_horizontal_speed_squared():
    vel = torch.zeros(2, 3, 3, dtype=F64)
    vel[:, 1] = torch.tensor([0.3, -0.4, 2.0], dtype=F64)  # left foot: 0.5 m/s horizontal
    vel[:, 2] = torch.tensor([0.1, 0.0, 0.0], dtype=F64)  # right foot: 0.1 m/s
    force = torch.full((2, 3), LOAD, dtype=F64)
    force[1, 2] = 0.0  # env 1: the right foot is in the air (its speed is free)
    slip = g.feet_slip(_env(vel=vel, force=force))
    assert slip[0] == pytest.approx(0.25 + 0.01) and slip[1] == pytest.approx(0.25)
    moving = lambda e: torch.tensor([False, True])  # noqa: E731
    assert g.feet_slip(_env(vel=vel, force=force), moving=moving).tolist() == [0.0,
                                                                                pytest.approx(0.25)]


@pytest.mark.parametrize("tilt", [0.0, 0.1, 0.6, 1.2])
@pytest.mark.parametrize("body", ["base", "torso"])
def test_orientation_is_sin_squared_of_the_tilt(tilt, body):
    # A tilt about a horizontal axis (1, 1, 0)/√2, after a yaw that must not matter.
    h, yaw = tilt / 2, 0.7
    tilt_q = torch.tensor([math.cos(h), math.sin(h) / math.sqrt(2), math.sin(h) / math.sqrt(2), 0])
    w1, z1 = math.cos(yaw / 2), math.sin(yaw / 2)
    w2, x2, y2, z2 = tilt_q.tolist()
    quat = torch.tensor([[w1 * w2 - z1 * z2, w1 * x2 - z1 * y2, w1 * y2 + z1 * x2,
                          w1 * z2 + z1 * w2]] * 2, dtype=F64)
    value = g.base_orientation(_env(quat=quat), body=body)
    assert torch.allclose(value, torch.full((2,), math.sin(tilt) ** 2, dtype=F64), atol=1e-12)


def test_base_height_is_the_squared_error_to_the_target():
    pos = torch.tensor([[0.0, 0.0, 0.81], [1.0, 2.0, 0.51]], dtype=F64)
    value = g.base_height(_env(pos=pos), target=0.81)
    assert value[0] == pytest.approx(0.0) and value[1] == pytest.approx(0.09)


def test_single_stance_and_flight_count_loaded_feet():
    force = torch.tensor([[0, LOAD, LOAD], [0, LOAD, 0.0], [0, 0.0, 0.5]], dtype=F64)
    env = _env(n=3, force=force)  # both down; one down; none (0.5 N is below 1 N)
    assert g.single_stance(env).tolist() == [0.0, 1.0, 0.0]
    assert g.flight(env).tolist() == [0.0, 0.0, 1.0]
    gate = lambda e: torch.tensor([True, False, True])  # noqa: E731
    assert g.single_stance(env, moving=gate).tolist() == [0.0, 0.0, 0.0]


def test_a_moving_that_is_no_function_is_refused():
    with pytest.raises(ValueError, match="moving=1"):
        g.feet_slip(_env(), moving=1)
