"""DAgger labels come from the active phase's teacher; teacher inputs built from the env."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from sparsetrav.core.learn.distill import PhaseDistillation, PhaseTeacher, load_phase_teacher
from sparsetrav.tasks.brachiation.contract import first_bar_goal_command


class Constant(torch.nn.Module):
    def __init__(self, value: float) -> None:
        super().__init__()
        self.value = value

    def forward(self, obs):
        return torch.full((obs.batch_size[0], 4), self.value)


def _obs(phases):
    n = len(phases)
    return TensorDict({"x": torch.randn(n, 3), "command": torch.randn(n, 3),
                       "phase": torch.tensor(phases, dtype=torch.float32).view(n, 1)},
                      batch_size=[n])


def test_label_is_active_phase_teacher():
    teacher = PhaseTeacher([Constant(10.0), Constant(20.0), Constant(30.0)], 4)
    phases = [0, 2, 1, 2, 0, 1]
    labels = teacher(_obs(phases))
    expect = torch.tensor([10.0, 30.0, 20.0, 30.0, 10.0, 20.0])[:, None].expand(-1, 4)
    torch.testing.assert_close(labels, expect)


def test_unknown_phase_raises():
    with pytest.raises(ValueError, match="phase ids"):
        PhaseTeacher([Constant(1.0)], 4)(_obs([0, 1]))


def test_adapter_applies_to_its_phase_only():
    class FirstCommand(torch.nn.Module):
        def forward(self, obs):
            return obs["command"][:, :1].expand(-1, 4)

    def seven(obs):
        out = obs.copy()
        out["command"] = torch.full_like(obs["command"], 7.0)
        return out

    obs = _obs([0, 1, 0])
    labels = PhaseTeacher([FirstCommand(), FirstCommand()], 4, [seven, None])(obs)
    assert (labels[[0, 2]] == 7.0).all()
    torch.testing.assert_close(labels[1], obs["command"][1, :1].expand(4))


def test_dagger_stores_active_teacher_labels():
    obs = _obs([1, 0, 2])
    student = MLPModel(obs, {"student": ["x"]}, "student", 4, hidden_dims=[8])
    teacher = PhaseTeacher([Constant(-1.0), Constant(0.5), Constant(2.0)], 4)
    storage = RolloutStorage("distillation", 3, 2, obs, [4])
    alg = PhaseDistillation(student, teacher, storage, phase_names=("a", "b", "c"),
                            gradient_length=2)
    with torch.inference_mode():
        for _ in range(2):
            actions = alg.act(obs)
            alg.process_env_step(obs, torch.zeros(3), torch.zeros(3, dtype=torch.bool), {})
    torch.testing.assert_close(actions, student(obs).detach())  # DAgger: the student acts
    expect = torch.tensor([0.5, -1.0, 2.0])[:, None].expand(3, 4)
    for t in range(2):
        torch.testing.assert_close(storage.privileged_actions[t], expect)
    with torch.no_grad():  # the student before the update: both steps share one backward
        err = (student(obs) - expect).square().mean(dim=1)
    losses = alg.update()
    # Each phase's BC loss is measured against its own teacher's constant (rows: b, a, c).
    assert losses["bc_a"] == pytest.approx(err[1].item(), rel=1e-5)
    assert losses["bc_b"] == pytest.approx(err[0].item(), rel=1e-5)
    assert losses["bc_c"] == pytest.approx(err[2].item(), rel=1e-5)
    assert losses["bc"] == pytest.approx(err.mean().item(), rel=1e-5)


def test_missing_teacher_names_the_phase():
    with pytest.raises(ValueError, match="--teacher brachiate=RUN"):
        load_phase_teacher({"jump_up": "a", "jump_down": "b"}, "traverse",
                           ("jump_up", "brachiate", "jump_down"), _obs([0]), 23)
    with pytest.raises(ValueError, match="--teacher ducking=RUN"):
        load_phase_teacher({"brachiate": "a"}, "ducking", ("main",), _obs([0]), 23)


def test_first_bar_command_matches_jump_up_env():
    """The jump-up task's own command is the first-bar goal: the adapter must rebuild it
    from the privileged bar slots alone (checks the layout assumption)."""
    from sparsetrav.core.env.factory import make_env

    env = make_env("jump_up", 2, ["task.lidar=false", "task.terrain_variants=2"])
    obs = env.get_observations()
    torch.testing.assert_close(first_bar_goal_command(obs)["command"], obs["command"],
                               atol=1e-5, rtol=0)


def test_teacher_actions_are_mapped_to_the_students_joint_targets():
    from sparsetrav.core.learn.action_space import ActionSpace

    joints = ("a", "b", "c", "d")
    # e.g. tucked legs, and a per-joint scale on the last joint (a forearm roll)
    teacher = ActionSpace(joints, (0.0, -1.2, 1.8, 0.5), (0.25, 0.25, 0.25, 1.0))
    student = ActionSpace(joints, (0.0, 0.0, 0.0, 0.5), 0.5)
    actions = torch.tensor([[1.0, -2.0, 0.0, 3.0], [0.0, 0.0, 0.0, 0.0]])
    mapped = teacher.to(student, actions)
    targets_t = torch.tensor(teacher.offset) + torch.tensor(teacher.scale) * actions
    targets_s = torch.tensor(student.offset) + torch.tensor(student.scale) * mapped
    assert torch.allclose(targets_t, targets_s, atol=1e-6)
    assert mapped[1].tolist() == pytest.approx([0.0, -2.4, 3.6, 0.0])

    phase = PhaseTeacher([Constant(0.0), Constant(1.0), Constant(0.0)], 4,
                         action_maps=[lambda a: teacher.to(student, a), None, None])
    labels = phase(_obs([0, 1, 2]))
    assert labels[0].tolist() == pytest.approx([0.0, -2.4, 3.6, 0.0])
    assert labels[1].tolist() == [1.0] * 4 and labels[2].tolist() == [0.0] * 4
    with pytest.raises(ValueError, match="different joints"):
        teacher.to(ActionSpace(("x",) * 4, (0.0,) * 4, 0.5), actions)
