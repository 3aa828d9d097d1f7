"""Per-joint action scales: the env's targets, the checks on bad entries, and old files."""

import json

import pytest
import torch

from sparsetrav.core.env.action_scale import action_scales
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.action_space import ActionSpace


def test_named_joints_get_their_own_scale():
    s = action_scales(0.25, ["b=1.0"], ["a", "b", "c"])
    assert s.tolist() == [0.25, 1.0, 0.25]


@pytest.mark.parametrize("entry,match", [("b", "JOINT_NAME=SCALE"), ("z=1", "not an action joint"),
                                         ("b=x", "must be a number"), ("b=0", "must be > 0")])
def test_bad_entries_name_the_field_and_the_fix(entry, match):
    with pytest.raises(ValueError, match=match):
        action_scales(0.25, [entry], ["a", "b", "c"])


def test_ladder_task_targets_use_the_forearm_roll_scale():
    env = make_env("jump_down", 2, ["env.sim.nthread=1", "env.randomization.enabled=false",
                                    "task.lidar=false"])
    names = env.pipeline.joints.names
    action_names = [names[i] for i in env.ids.action_joints.tolist()]
    roll = action_names.index("J17_ELBOW_YAW_L")
    knee = action_names.index("J03_KNEE_PITCH_L")
    actions = torch.zeros(env.num_envs, env.num_actions)
    actions[:, roll] = 1.0
    actions[:, knee] = 1.0
    env.step(actions)
    offset = env.action_offset[env.ids.action_joints]
    delta = env.targets[:, env.ids.action_joints] - offset
    assert delta[0, roll].item() == pytest.approx(1.0)
    assert delta[0, knee].item() == pytest.approx(env.task.config.action_scale)
    space = ActionSpace.of_env(env)
    assert space.scale[roll] == 1.0 and space.scale[knee] == 0.25


def test_action_space_files_with_one_float_still_load(tmp_path):
    (tmp_path / "action_space.json").write_text(json.dumps(
        {"joints": ["a", "b"], "offset": [0.0, 0.1], "scale": 0.25}))
    assert ActionSpace.load(tmp_path).scale == (0.25, 0.25)
