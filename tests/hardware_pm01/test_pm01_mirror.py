"""The PM-01's left/right joint mirror, derived from names and axes, checked by kinematics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sim.mirror import POLAR, QUAT, joint_mirror, mirror_partners
from sparsetrav.hardware.pm01.model import JOINT_NAMES

M = np.diag(POLAR)


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return get_registry().get("robot", "pm01").build_scene("standing").compile()


def test_pairs_and_signs_follow_names_and_axes(model):
    mirror = joint_mirror(model, JOINT_NAMES)
    pairs = {JOINT_NAMES[i]: JOINT_NAMES[int(p)] for i, p in enumerate(mirror.perm)}
    assert pairs["J00_HIP_PITCH_L"] == "J06_HIP_PITCH_R"
    assert pairs["J22_ELBOW_YAW_R"] == "J17_ELBOW_YAW_L"
    assert pairs["J12_WAIST_YAW"] == "J12_WAIST_YAW"
    flipped = {n for n, s in zip(JOINT_NAMES, mirror.sign.tolist(), strict=True) if s < 0}
    # Roll and yaw joints (and the forearm roll, named ELBOW_YAW) flip; pitch joints keep.
    assert flipped == {n for n in JOINT_NAMES if "ROLL" in n or "YAW" in n}
    twice = mirror.angles(mirror.angles(torch.arange(24.0)[None]))
    assert torch.equal(twice, torch.arange(24.0)[None])


def test_mirrored_joints_give_mirrored_bodies(model):
    """FK of the mirrored configuration (base mirrored too) = every body's position mirrored
    (y -> -y) at its partner, and its orientation M R M, for random configurations."""
    mirror = joint_mirror(model, JOINT_NAMES)
    qadr = np.array([model.jnt_qposadr[model.joint(n).id] for n in JOINT_NAMES])
    robot = [b for b in range(model.nbody) if model.body_rootid[b] == model.body("LINK_BASE").id]
    names = [model.body(b).name for b in robot]
    partner = [robot[i] for i in mirror_partners(names)]
    assert partner != robot  # the hooks, feet and limbs do trade places
    rng = np.random.default_rng(0)
    data, image = mujoco.MjData(model), mujoco.MjData(model)
    worst_pos, worst_rot = 0.0, 0.0
    for _ in range(20):
        data.qpos[:] = model.qpos0
        data.qpos[:3] = rng.uniform(-0.5, 0.5, 3)
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        data.qpos[qadr] = rng.uniform(-0.8, 0.8, len(qadr))
        image.qpos[:] = data.qpos
        image.qpos[:3] = M @ data.qpos[:3]
        image.qpos[3:7] = np.array(QUAT) * data.qpos[3:7]
        image.qpos[qadr] = mirror.angles(torch.from_numpy(data.qpos[qadr])).numpy()
        mujoco.mj_kinematics(model, data)
        mujoco.mj_kinematics(model, image)
        for b, p in zip(robot, partner, strict=True):
            worst_pos = max(worst_pos, np.abs(image.xpos[p] - M @ data.xpos[b]).max())
            rot = M @ data.xmat[b].reshape(3, 3) @ M
            worst_rot = max(worst_rot, np.abs(image.xmat[p].reshape(3, 3) - rot).max())
    # Measured 1.1 mm / 0.004 (seed 0): the CAD's elbow pitch axes are 0.31 deg from
    # mirrored, which swings the forearm and hook; a wrong sign or pair is off by ~0.1 m.
    assert worst_pos < 2e-3, worst_pos
    assert worst_rot < 1e-2, worst_rot


def test_unpaired_side_name_is_refused():
    with pytest.raises(ValueError, match="no mirror partner"):
        mirror_partners(["J00_HIP_PITCH_L", "J01_KNEE_PITCH_R"])
