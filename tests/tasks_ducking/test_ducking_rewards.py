"""Each task reward term, termination and the success flag against hand-computed values on
constructed states (qpos/qvel written through the backend)."""

from __future__ import annotations

import math

import torch

from sparsetrav.core.config import apply_overrides
from sparsetrav.tasks.ducking import ducking as d
from sparsetrav.tasks.ducking import rewards as r
from sparsetrav.tasks.ducking.terminations import tilt_angle

F64 = torch.float64


def _standing(env):
    """(N, nq), (N, nv) of the stand keyframe in every env."""
    env.backend.reset(None, keyframe=env.task.stand_key)
    return env.backend.qpos.clone(), torch.zeros_like(env.backend.qvel)


def _yaw_quat(yaw: float) -> torch.Tensor:
    return torch.tensor([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)], dtype=F64)


def _compute(env) -> None:
    """Run the env's reward manager on the current state, as ``step`` would after physics."""
    env.task.failures(env)
    # ``body_lin_vel`` (base block's contact sliding) is only set by a step; bodies are at rest.
    env.body_lin_vel = torch.zeros_like(env.backend.xpos)
    env.rewards.compute(env)


def _term(env, name: str) -> torch.Tensor:
    """The weighted value the reward manager gave ``name`` at its last compute."""
    return env.rewards.step_terms[:, env.rewards.names.index(name)]


def test_goal_terms_on_constructed_states(fixed_bar_env):
    env, task = fixed_bar_env, fixed_bar_env.task
    qpos, qvel = _standing(env)
    # env 0: base at the origin heading 0.2 rad, goal at (1.0, 0.5): far from it.
    qpos[0, :2] = torch.tensor([0.0, 0.0], dtype=F64)
    qpos[0, 3:7] = _yaw_quat(0.2)
    # env 1: base on its goal, moving at (0.3, 0.4) m/s.
    qpos[1, :2] = torch.tensor([-1.0, 0.4], dtype=F64)
    qvel[1, :2] = torch.tensor([0.3, 0.4], dtype=F64)
    env.backend.set_state(None, qpos, qvel)
    task.goal[:] = torch.tensor([[1.0, 0.5], [-1.0, 0.4], [1.0, 0.5], [1.0, 0.5]], dtype=F64)

    sigma = 0.3
    tracking = r.goal_tracking(env, sigma=sigma)
    assert math.isclose(tracking[0], 1.0 / (1.0 + 1.25 / sigma), rel_tol=1e-12)
    assert math.isclose(tracking[1], 1.0, rel_tol=1e-12)

    heading = r.heading(env)
    assert math.isclose(heading[0], math.atan2(0.5, 1.0) - 0.2, rel_tol=1e-9)
    assert heading[1] == 0.0  # at the goal heading is free

    still = r.stand_still(env)
    assert still[0] == 0.0  # away from the goal speed is free
    assert math.isclose(still[1], 0.5, rel_tol=1e-12)

    # Goal in the base yaw frame: (1, 0.5) seen from heading 0.2 rad.
    rel = task.goal_in_base(env)[0]
    c, s = math.cos(0.2), math.sin(0.2)
    assert torch.allclose(rel, torch.tensor([c * 1.0 + s * 0.5, -s * 1.0 + c * 0.5], dtype=F64))
    assert torch.allclose(task.command(env).double(), task.goal_in_base(env))

    # The manager scales rate terms by dt and the weight.
    _compute(env)
    w, dt = {name: t.weight for name, t in task.config.rewards.items()}, env.dt
    assert math.isclose(_term(env, "goal_tracking")[0], w["goal_tracking"] * dt * tracking[0],
                        rel_tol=1e-6)
    assert math.isclose(_term(env, "heading")[0], w["heading"] * dt * heading[0], rel_tol=1e-6)
    assert math.isclose(_term(env, "stand_still")[1], w["stand_still"] * dt * 0.5,
                        rel_tol=1e-6)


def test_progress_counts_whole_2cm_steps_of_closest_approach(fixed_bar_env):
    env, task = fixed_bar_env, fixed_bar_env.task
    qpos, qvel = _standing(env)
    qpos[:, :2] = 0.0
    env.backend.set_state(None, qpos, qvel)
    task.goal[:] = torch.tensor([3.0, 0.0], dtype=F64)
    task.closest[:] = torch.tensor([3.05, 3.0, 2.9, 3.019], dtype=F64)
    task.post_physics(env)
    # 5 cm closer than ever: 2 points, 1 cm carried over; no closer / farther / < 2 cm: 0.
    assert torch.equal(r.progress(env), torch.tensor([2.0, 0.0, 0.0, 0.0], dtype=F64))
    assert torch.allclose(task.closest, torch.tensor([3.01, 3.0, 2.9, 3.019], dtype=F64))
    task.post_physics(env)  # same state: nothing new
    assert torch.equal(r.progress(env), torch.zeros(4, dtype=F64))
    qpos[:, 0] = 0.015  # 1.5 cm closer: env 0 has 2.5 cm of new approach, env 3 3.4 cm
    env.backend.set_state(None, qpos, qvel)
    task.post_physics(env)
    assert torch.equal(r.progress(env), torch.tensor([1.0, 0.0, 0.0, 1.0], dtype=F64))
    _compute(env)  # an event term: weight per point, no dt
    assert math.isclose(_term(env, "progress")[0], task.config.rewards["progress"].weight,
                        rel_tol=1e-6)


def test_overhead_contact_counts_the_head_under_a_low_bar(fixed_bar_env):
    env, task = fixed_bar_env, fixed_bar_env.task
    qpos, qvel = _standing(env)
    env.backend.set_state(None, qpos, qvel)
    # The head sphere (r = 9 cm) against the fixed bar (axis x = 2 m, underside 1.36 m, r = 1 cm).
    head = env.backend.layout.geom("body_head_yaw_sphere0")
    centre = env.backend.output("geom_xpos")[0, head].clone()
    radius = float(env.model.geom_size[head, 0])
    bar_x, underside = 2.0, 1.36
    # Put the bar 3 cm behind the head centre, clear of the lidar housing in front of it:
    # there the sphere top is at z + sqrt(r² - 0.03²), 2.7 cm into the bar.
    qpos[0, 0] = bar_x + 0.03 - centre[0]
    top = centre[2] + math.sqrt(radius**2 - 0.03**2)
    assert top - underside > 0.02
    qpos[1, 0] = bar_x - 1.0  # env 1: 1 m before the bar, touching nothing
    env.backend.set_state(None, qpos, qvel)
    contacts = task.overhead_contacts(env)
    touching = [env.backend.layout.body_names[int(b)] for b in task.upper_bodies[contacts[0]]]
    assert touching == ["LINK_HEAD_YAW"]
    assert torch.equal(r.overhead_contact(env)[:2], torch.tensor([1.0, 0.0], dtype=F64))
    # The episode is marked touched, which vetoes success even at the goal.
    task.post_physics(env)
    assert task.touched[0] and not task.touched[1]
    task.reached[:] = True
    assert task.success(env)[:2].tolist() == [False, True]
    # The shared base block sees it too (undesired contact excludes only hands and feet).
    _compute(env)
    w = task.config.rewards["overhead_contact"].weight
    assert math.isclose(_term(env, "overhead_contact")[0], w * env.dt, rel_tol=1e-6)
    assert _term(env, "undesired_contact")[0] < 0


def test_fall_terminations_and_penalty(fixed_bar_env):
    env, task = fixed_bar_env, fixed_bar_env.task
    qpos, qvel = _standing(env)
    qpos[1, 2] = 0.25  # below base_too_low's min_height = 0.3 m
    tilt = 1.2  # > torso_tilt's max_tilt = 1.0 rad, about the x axis
    qpos[2, 3:7] = torch.tensor([math.cos(tilt / 2), math.sin(tilt / 2), 0.0, 0.0], dtype=F64)
    qpos[3, 3:7] = torch.tensor([math.cos(0.45), 0.0, math.sin(0.45), 0.0], dtype=F64)  # 0.9
    env.backend.set_state(None, qpos, qvel)
    fails = task.failures(env)
    assert fails["base_too_low"].tolist() == [False, True, False, False]
    assert fails["torso_tilt"].tolist() == [False, False, True, False]
    assert torch.allclose(tilt_angle(env.backend.xquat[:, env.ids.torso])[2:],
                          torch.tensor([1.2, 0.9], dtype=F64), atol=1e-6)
    _compute(env)
    assert _term(env, "fall").tolist() == [0.0, -200.0, -200.0, 0.0]


def test_reward_block_is_the_documented_one(fixed_bar_env):
    terms = {t.name: (t.weight, t.dt_scaled) for t in fixed_bar_env.task.reward_terms()}
    assert terms == {"goal_tracking": (10.0, True), "heading": (-0.5, True),
                     "stand_still": (-1.0, True), "overhead_contact": (-5.0, True),
                     "progress": (3.0, False), "fall": (-200.0, False),
                     "success": (0.0, False)}  # the success bonus, 0 (no term) by default
    # The env adds the shared base block in front of them.
    assert fixed_bar_env.rewards.names[0] == "undesired_contact"


def test_a_new_disturbance_wrench_is_not_an_obstacle_contact(make_ducking_env):
    # Domain randomization on: every env draws a new torso wrench right after this step's
    # physics. Standing at level 0 (bars at 1.5 m, >= 0.5 m ahead) nothing touches a bar.
    env = make_ducking_env(num_envs=4)
    env.disturbances.force_timer[:] = 0.0
    before = env.backend.xfrc_applied[:, env.ids.torso].clone()
    env.step(torch.zeros(env.num_envs, env.num_actions))
    assert not torch.allclose(env.backend.xfrc_applied[:, env.ids.torso], before)
    assert not env.task.overhead_contacts(env).any()
    assert not env.task.touched.any()


def test_reward_block_is_config_data_with_the_old_keys_as_aliases():
    cfg = apply_overrides(d.DuckingConfig(), ["rewards.goal_sigma=0.5", "rewards.progress=1",
                                            "rewards.heading.weight=0"])
    assert cfg.rewards["goal_tracking"].params == {"sigma": 0.5}
    weights = {t.name: t.weight for t in d.DuckingTask(cfg).reward_terms()}
    assert weights["progress"] == 1.0 and weights["heading"] == 0.0
