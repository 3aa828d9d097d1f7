"""Zero action is a pose the task can start from: jump-up stands, the hanging tasks hang."""

from __future__ import annotations

import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.action_space import ActionSpace

QUIET = ["task.lidar=false", "env.randomization.enabled=false", "task.terrain_variants=2"]


def test_jump_up_stands_at_zero_action_and_records_its_action_space(tmp_path):
    env = make_env("jump_up", 2, QUIET)
    z0 = float(env.base_pos[0, 2])
    for _ in range(50):  # 1 s
        env.step(torch.zeros(2, env.num_actions))
    # Standing base height of the PM-01 keyframe ~0.81 m; a collapse ends below 0.5 m.
    assert abs(float(env.base_pos[0, 2]) - z0) < 0.05
    space = ActionSpace.of_env(env)
    legs = [i for i, n in enumerate(space.joints) if "KNEE" in n or "HIP_PITCH" in n]
    defaults = env.pipeline.joints.default_pos[env.ids.action_joints]
    assert all(abs(space.offset[i] - float(defaults[i])) < 1e-9 for i in legs)
    assert ActionSpace.load(space.save(tmp_path).parent) == space


def test_brachiate_keeps_the_tucked_hang_pose():
    env = make_env("brachiate", 2, QUIET)
    space = ActionSpace.of_env(env)
    knee = space.joints.index("J03_KNEE_PITCH_L")
    assert space.offset[knee] > 1.5  # knees tucked: feet clear of the ground while hanging
