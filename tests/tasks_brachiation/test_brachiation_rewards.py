"""Task-specific reward terms against hand-computed values on constructed states."""

from __future__ import annotations

import math

import pytest
import torch

from sparsetrav.core.env.reward_terms import term_fn
from sparsetrav.tasks.brachiation.brachiate import Brachiate, BrachiateConfig
from sparsetrav.tasks.brachiation.geometry import closest_on_bars
from sparsetrav.tasks.brachiation.hang_start import (
    NominalPoseConfig,
    nominal_pose,
    settle_hang_starts,
)
from sparsetrav.tasks.brachiation.jump_down import JumpDown, JumpDownConfig
from sparsetrav.tasks.brachiation.jump_up import JumpUp, JumpUpConfig
from sparsetrav.tasks.brachiation.progress import ClosestApproach


def paid(env, name: str) -> torch.Tensor:
    """(N,) unweighted value of the task's declared reward term ``name``."""
    return term_fn(env.task.config.rewards[name])(env)


def _move_base(env, dx: float = 0.0, dy: float = 0.0, yaw: float | None = None,
               qpos: torch.Tensor | None = None) -> None:
    q = (env.backend.qpos.clone() if qpos is None else qpos.expand(env.num_envs, -1).clone())
    q[:, 0] += dx
    q[:, 1] += dy
    if yaw is not None:
        q[:, 3:7] = torch.tensor([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
    env.backend.set_state(None, q, torch.zeros_like(env.backend.qvel))
    env.task.observe(env)


# -- progress: +1 per 2 cm of NEW closest approach ---------------------------------------
def test_closest_approach_counts_whole_new_steps_only():
    p = ClosestApproach(num_envs=1, num_points=1, step_m=0.02)
    p.reset(torch.tensor([0]), torch.tensor([[0.10]]))
    sequence = [(0.075, 1), (0.07, 0), (0.05, 1), (0.20, 0), (0.09, 0), (0.01, 2)]
    for d, expected in sequence:
        assert p.update(torch.tensor([[d]])).item() == expected, d
    assert p.best.item() == pytest.approx(0.02)
    assert p.steps_since.item() == 0
    p.update(torch.tensor([[0.5]]))
    assert p.steps_since.item() == 1


# -- brachiate ---------------------------------------------------------------------------
@pytest.fixture
def brachiate(make_env):
    return make_env(Brachiate, BrachiateConfig)


def test_goal_tracking_is_one_over_one_plus_d2_over_0p3(brachiate):
    env, task = brachiate, brachiate.task
    for d in (0.0, 0.5, 1.3):
        task.goal.goal_xy[:] = env.base_pos[:, :2] + torch.tensor([d, 0.0], dtype=torch.float64)
        expected = 1.0 / (1.0 + d**2 / 0.3)
        torch.testing.assert_close(paid(env, "goal_tracking"), torch.full((2,), expected,
                                                                      dtype=torch.float64))


def _goal_at_bar(env, bar: int) -> None:
    ids = torch.arange(env.num_envs)
    centres = env.task.ladder.of_env("centres")
    env.task.goal.reset(ids, centres[:, bar, :2], bar=torch.full((env.num_envs,), bar))


def test_brachiate_progress_pays_base_and_hands_per_2cm(brachiate):
    env, task = brachiate, brachiate.task
    _goal_at_bar(env, 1)  # the next bar, along +x
    task.begin(env, torch.arange(2))
    _move_base(env, dx=0.05)  # every point 5 cm closer (ladder tilt <= 5 deg): 2 steps each
    task.bookkeep(env)
    for name in ("progress_base", "progress_hand_l", "progress_hand_r"):
        torch.testing.assert_close(paid(env, name), torch.full((2,), 2.0, dtype=torch.float64))
    _move_base(env, dx=-0.10)  # moving away pays nothing
    task.bookkeep(env)
    assert (paid(env, "progress_base") == 0).all()


def test_hook_progress_measures_the_distance_to_a_seat_on_the_goal_bar(brachiate):
    """The hooks' target is the goal bar's axis in 3-D (seated: the start's seat error);
    lifting the robot 0.1 m above that seat adds the lift, the planar distance does not
    see it; a goal given without a bar falls back to the planar distance."""
    env, task = brachiate, brachiate.task
    start = env.backend.qpos.clone()
    c = task.contacts
    _, foot, _ = closest_on_bars(c.hand_point, task.ladder.of_env("endpoints"),
                                 task.ladder.of_env("valid"))
    offset = c.hand_point - foot  # (N, 2, 3) hook cup line relative to the bar 0 axis
    seat_error = c.hand_bar_dist.clone()
    centres = task.ladder.of_env("centres")
    _goal_at_bar(env, 1)
    for lift in (0.0, 0.1):
        q = start.clone()
        q[:, :3] += centres[:, 1] - centres[:, 0]
        q[:, 2] += lift
        env.backend.set_state(None, q, torch.zeros_like(env.backend.qvel))
        task.observe(env)
        lifted = offset + torch.tensor([0.0, 0.0, lift], dtype=torch.float64)
        expected = (torch.linalg.norm(lifted, dim=-1) - task.cup_offset).clamp(min=0.0)
        if lift == 0.0:
            torch.testing.assert_close(expected, seat_error, atol=1e-9, rtol=0)
        torch.testing.assert_close(task.hook_to_goal_bar(env), expected, atol=1e-9, rtol=0)
    assert (task.hook_to_goal_bar(env) > 0.05).all()  # the lift is seen (beside the cup: < 0.1)
    planar = task.goal.distance_xy(c.hand_point)
    task.goal.bar[:] = -1
    torch.testing.assert_close(task.hook_to_goal_bar(env), planar)
    assert (planar > 0.15).all()  # the hooks' lateral offset from the bar's centre


def test_stagnation_terminates_away_from_the_goal_only(brachiate):
    env, task = brachiate, brachiate.task
    task.goal.goal_xy[:] = env.base_pos[:, :2] + torch.tensor([1.0, 0.0], dtype=torch.float64)
    task.begin(env, torch.arange(2))
    task.progress.steps_since[:] = round(task.stagnation_s / env.dt)
    task.bookkeep(env)
    assert task.failures(env)["stagnation"].all() and (paid(env, "stagnation") == 1).all()
    task.goal.goal_xy[:] = env.base_pos[:, :2]
    task.bookkeep(env)
    assert not task.failures(env)["stagnation"].any()


def test_no_stagnation_after_the_goal_was_reached(brachiate):
    """Hanging on just outside the goal radius after reaching it is no stagnation (its
    failure would erase the success); an env that never reached the goal stagnates."""
    env, task = brachiate, brachiate.task
    task.begin(env, torch.arange(2))
    assert task.contacts.hanging.all()
    r = task.config.goal_radius
    task.goal.goal_xy[:] = env.base_pos[:, :2] + torch.tensor([0.5 * r, 0.0],
                                                              dtype=torch.float64)
    task.goal.bar[:] = 0  # the bar the hooks hold
    task.contacts.hanging[1] = False  # env 1 passes the goal without hanging
    task.bookkeep(env)
    assert task.reached.tolist() == [True, False]
    task.goal.goal_xy[:] += torch.tensor([2.0 * r, 0.0], dtype=torch.float64)  # drifted off
    task.progress.steps_since[:] = round(task.stagnation_s / env.dt) + 1
    task.bookkeep(env)
    assert task.failures(env)["stagnation"].tolist() == [False, True]
    assert task.success(env).tolist() == [True, False]


def test_brachiate_success_is_the_goal_reached_while_hanging_and_it_sticks(brachiate):
    """The suite's "Brach": base within goal_radius while hanging with a hook on the goal
    bar, at any step; env 1 is at the goal but not hanging (hooks unloaded), so it does
    not count; nor does a base at the goal hanging from another bar."""
    env, task = brachiate, brachiate.task
    task.begin(env, torch.arange(2))
    assert task.contacts.hanging.all()  # the settled hanging start
    assert (task.contacts.hand_bar == 0).all()
    r = task.config.goal_radius
    task.goal.goal_xy[:] = env.base_pos[:, :2]
    task.goal.bar[:] = 1  # at the goal point, but both hooks on bar 0
    task.bookkeep(env)
    assert not task.success(env).any()
    task.goal.bar[:] = 0
    task.goal.goal_xy[:] = env.base_pos[:, :2] + torch.tensor([2.0 * r, 0.0],
                                                              dtype=torch.float64)
    task.bookkeep(env)
    assert not task.success(env).any()  # hanging, but twice the radius away
    task.goal.goal_xy[:] = env.base_pos[:, :2] + torch.tensor([0.5 * r, 0.0],
                                                              dtype=torch.float64)
    task.contacts.hanging[1] = False
    task.bookkeep(env)
    assert task.success(env).tolist() == [True, False]
    task.goal.goal_xy[:] += torch.tensor([3.0 * r, 0.0], dtype=torch.float64)  # moved on
    task.bookkeep(env)
    assert task.success(env).tolist() == [True, False]  # reached once is reached
    task.begin(env, torch.arange(2))
    assert not task.success(env).any()  # a new episode starts unreached


# -- jump-up (hanging states from the same settle routine the hanging tasks use) ---------
@pytest.fixture
def jump_up(make_env):
    return make_env(JumpUp, JumpUpConfig)


def _hang(env, bar: int = 0) -> None:
    # The hanging tasks' tucked pose: jump-up's own nominal stands (legs straight),
    # which at the lowest ladder would put the feet on the ground.
    task, tucked = env.task, NominalPoseConfig()
    starts = settle_hang_starts(env, task.ladder, torch.full((2,), bar), task.ref,
                                nominal_pose(env, task.ref, tucked), tucked)
    task.ladder.assign(env, torch.arange(2), torch.arange(2))
    env.actuated.reset()
    env.backend.set_state(None, starts.qpos, torch.zeros_like(env.backend.qvel))
    task.observe(env)


def test_jump_up_contact_terms_standing_vs_hanging(jump_up):
    env, task = jump_up, jump_up.task
    # Standing behind the bar (after reset): no hook contact, nothing at the bar.
    assert (paid(env, "contact_at_bar") == 0).all() and (paid(env, "grasp_load") == 0).all()
    _hang(env)
    torch.testing.assert_close(paid(env, "contact_at_bar"), torch.full((2,), 2.0,
                                                                    dtype=torch.float64))
    # Hanging still: the hooks carry the robot's weight (grasp load / weight ~ 1).
    assert ((paid(env, "grasp_load") - 1.0).abs() < 0.25).all(), paid(env, "grasp_load")
    # Cup centres and the torso sit at their hang targets: both kernels near 1.
    assert (task.contacts.hand_bar_dist < 0.01).all()
    assert (paid(env, "hand_tracking") > 0.97).all() and (paid(env, "torso_tracking") > 0.9).all()


def test_jump_up_hold_and_hang_bonus_need_hold_time(jump_up):
    env, task = jump_up, jump_up.task
    _hang(env)
    hold_steps = math.ceil(task.config.hold_s / env.dt)
    task.begin(env, torch.arange(2))
    for step in range(hold_steps + 1):
        task.bookkeep(env)
        expected = 1.0 if step + 1 >= hold_steps else 0.0
        assert (paid(env, "hold_bonus") == expected).all(), step
        assert (paid(env, "hang_bonus") == expected).all(), step


def test_jump_up_success_is_the_suites_up_a_swinging_hang_counts(jump_up):
    """Success = hanging ``success_hang_s`` in a row (the sim-to-sim suite's "Up"); the hang
    bonus alone asks for stillness. Env 0 swings at 1 m/s, env 1 hangs still."""
    env, task = jump_up, jump_up.task
    _hang(env)
    qvel = torch.zeros_like(env.backend.qvel)
    qvel[0, 0] = 1.0  # base x speed above still_speed (0.5 m/s)
    env.backend.set_state(None, env.backend.qpos.clone(), qvel)
    task.observe(env)
    assert task.contacts.hanging.all()
    need = math.ceil(task.config.success_hang_s / env.dt - 1e-9)
    hold = math.ceil(task.config.hold_s / env.dt)
    task.begin(env, torch.arange(2))
    for step in range(need):
        assert not task.success(env).any(), step
        task.bookkeep(env)
        if step + 1 >= hold:
            assert paid(env, "hang_bonus").tolist() == [0.0, 1.0], step
    assert task.success(env).all()
    # One step without the hang resets the run: success needs the hang in a row.
    task.begin(env, torch.arange(2))
    for step in range(2 * need):
        task.contacts.hanging[:] = step != need - 1
        task.bookkeep(env)
        assert task.success(env).all() == (step >= 2 * need - 1), step

def test_jump_up_progress_torso_counts_2cm_steps(jump_up):
    env, task = jump_up, jump_up.task
    task.begin(env, torch.arange(2))
    before = task.torso_distance(env)
    _move_base(env, dx=0.07)  # toward the first bar, from behind it
    task.bookkeep(env)
    gained = torch.floor((before - task.torso_distance(env)) / 0.02).clamp(min=0)
    assert (gained >= 1).all()
    torch.testing.assert_close(paid(env, "progress_torso"), gained)


# -- jump-down ---------------------------------------------------------------------------
@pytest.fixture
def jump_down(make_env):
    return make_env(JumpDown, JumpDownConfig)


def _stand(env, dx: float = 0.0) -> None:
    q = env.task.stand_qpos.expand(env.num_envs, -1).clone()
    q[:, 0] += dx
    q[:, 2] -= 0.003  # soles 3 mm into the floor, as under load: the contacts carry force
    env.actuated.reset()
    env.backend.set_state(None, q, torch.zeros_like(env.backend.qvel))
    env.task.observe(env)


def test_jump_down_landing_terms_on_the_ground(jump_down):
    env, task = jump_down, jump_down.task
    _stand(env)
    task.goal.trigger[:] = False
    task.released[:] = False
    assert (paid(env, "landing_contact") == 0).all()
    # Trigger on but hooks never left the bar (standing under a low bar, still hooked):
    # nothing, or standing while hooked pays the landing terms.
    task.goal.trigger[:] = True
    assert (paid(env, "landing_contact") == 0).all()
    assert (paid(env, "root_height") == 0).all()
    task.bookkeep(env)  # trigger on, no hook at a bar: released
    assert task.released.all()
    torch.testing.assert_close(paid(env, "landing_contact"),
                               torch.full((2,), 2.0, dtype=torch.float64))
    sigma = task.config.root_height_sigma  # the base is 3 mm below its standing height
    torch.testing.assert_close(paid(env, "root_height"),
                               torch.full((2,), math.exp(-(0.003 / sigma) ** 2),
                                          dtype=torch.float64))
    # Stable landing: only at a time-out, only upright.
    env.terminated[:] = False
    env.episode_length_buf[:] = env.max_episode_length - 1
    assert (paid(env, "stable_landing") == 0).all()
    env.episode_length_buf[:] = env.max_episode_length
    torch.testing.assert_close(paid(env, "stable_landing"), torch.ones(2,
                                                                           dtype=torch.float64))
    q = env.backend.qpos.clone()
    q[:, 3:7] = torch.tensor([math.cos(0.5), math.sin(0.5), 0.0, 0.0])  # 57 deg roll
    env.backend.set_state(None, q)
    task.observe(env)
    assert (paid(env, "stable_landing") == 0).all()


def test_jump_down_heading_braking_and_bounds(jump_down):
    env, task = jump_down, jump_down.task
    _stand(env)
    _move_base(env, yaw=math.pi / 2)
    torch.testing.assert_close(paid(env, "heading"), torch.ones(2, dtype=torch.float64))
    _move_base(env, yaw=0.0)
    env.body_lin_vel = torch.zeros(2, env.model.nbody, 3, dtype=torch.float64)
    env.body_lin_vel[:, env.ids.foot_bodies, 2] = -1.5  # both feet near the ground, 1.5 m/s
    torch.testing.assert_close(paid(env, "descent_braking"),
                               torch.full((2,), 3.0, dtype=torch.float64))
    x_max = float(task.ladder.of_env("corridor")[:, 1].max())
    _move_base(env, dx=x_max + 0.5)
    task.bookkeep(env)
    assert task.failures(env)["out_of_bounds"].all()
    assert (paid(env, "out_of_bounds") == 1).all()


def test_jump_down_bar_contact_counts_only_after_release(jump_down):
    env, task = jump_down, jump_down.task
    env.task.reset(env, torch.arange(2))  # hanging
    assert task.contacts.hand_contact.all()
    task.released[:] = False
    assert (paid(env, "bar_contact_after_release") == 0).all()
    task.released[:] = True
    torch.testing.assert_close(paid(env, "bar_contact_after_release"),
                               torch.full((2,), 2.0, dtype=torch.float64))


def test_bad_config_names_the_field():
    with pytest.raises(ValueError, match=r"BrachiateConfig\.goal_radius"):
        BrachiateConfig(goal_radius=0.0)
    with pytest.raises(ValueError, match=r"JumpDownConfig\.trigger_delay_s"):
        JumpDownConfig(trigger_delay_s=(1.0, 0.5))
    with pytest.raises(ValueError, match=r"JumpUpConfig\.terrain_levels"):
        JumpUpConfig(terrain_levels=0)


@pytest.mark.parametrize("task_cls, cfg_cls", [(JumpUp, JumpUpConfig),
                                                (JumpDown, JumpDownConfig)])
def test_fall_costs_200_on_the_falling_step_only(make_env, task_cls, cfg_cls):
    env = make_env(task_cls, cfg_cls)
    task = env.task
    terms = {t.name: t for t in task.reward_terms()}
    assert terms["fall"].weight == -200.0 and not terms["fall"].dt_scaled
    assert (paid(env, "fall") == 0).all()  # standing / hanging: no fall
    qpos = env.backend.qpos.clone()
    qpos[0, 2] = task.fall_height - 0.05  # env 0's base below the fall height
    env.backend.set_state(None, qpos, torch.zeros_like(env.backend.qvel))
    assert paid(env, "fall").tolist() == [1.0, 0.0]
    assert task.failures(env)["fell"].tolist() == [True, False]


def test_jump_down_release_clearance_pulls_the_hooks_off_before_the_release(jump_down):
    env, task = jump_down, jump_down.task
    c, cfg = task.contacts, task.config
    task.goal.trigger[:] = torch.tensor([True, False])
    task.released[:] = False
    c.hand_bar_dist = torch.tensor([[cfg.grasp_radius, cfg.grasp_radius + 0.075],
                                    [1.0, 1.0]], dtype=torch.float64)
    # env 0: one hook on the bar (0), one half way to saturation (0.5): mean 0.25.
    # env 1: no trigger yet, nothing.
    torch.testing.assert_close(paid(env, "release_clearance"),
                               torch.tensor([0.25, 0.0], dtype=torch.float64))
    c.hand_bar_dist = torch.full((2, 2), 5.0, dtype=torch.float64)
    assert paid(env, "release_clearance")[0].item() == 1.0  # saturates
    task.released[:] = True
    assert (paid(env, "release_clearance") == 0).all()  # done once released


def test_jump_down_release_turn_pays_the_forearm_roll_that_frees_the_hook(jump_down):
    env, task = jump_down, jump_down.task
    task.goal.trigger[:] = torch.tensor([True, False])
    task.released[:] = False
    task.observe(env)
    hanging = paid(env, "release_turn")
    assert hanging[0].item() < 0.06  # plates in the swing plane (< 5 deg): normal along the bar
    assert hanging[1].item() == 0.0  # no trigger yet
    q = env.backend.qpos.clone()
    names = env.pipeline.joints.names
    for joint in ("J17_ELBOW_YAW_L", "J22_ELBOW_YAW_R"):  # the paper's release turn
        q[:, 7 + names.index(joint)] += math.pi / 2
    env.backend.set_state(None, q, torch.zeros_like(env.backend.qvel))
    task.observe(env)
    # Edge-on up to the roll axis' 12.9 deg tilt from the forearm (facts, axis_tilts_deg).
    assert paid(env, "release_turn")[0].item() > 0.85
    task.released[:] = True
    assert (paid(env, "release_turn") == 0).all()  # done once released
