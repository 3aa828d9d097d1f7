"""Randomized standing starts: no limb inside another, soles on the floor
(``core.env.standing_start``), on the ducking robot's standing keyframe."""

import pytest
import torch

from sparsetrav.core.env.randomization import InitialStateRandomization, perturb_initial_state
from sparsetrav.core.env.standing_start import StandingStartProbe, settle_standing_start

CFG = InitialStateRandomization()  # the paper's ±0.2 rad joint offsets


@pytest.fixture
def stand(make_ducking_env):
    env = make_ducking_env(num_envs=2, randomize=False)
    probe = StandingStartProbe(env.backend.model_of_env(0), env.ids.base)
    return probe, env.backend.qpos[0].clone()


def _draws(qpos0, n=128, seed=3):
    qpos, qvel = qpos0.expand(n, -1).clone(), torch.zeros(n, qpos0.shape[0] - 1,
                                                           dtype=torch.float64)
    gen = torch.Generator().manual_seed(seed)
    perturb_initial_state(qpos, qvel, CFG, gen)
    return qpos, gen


def test_the_raw_draws_put_soles_in_the_floor_and_feet_in_each_other(stand):
    probe, qpos0 = stand
    # The keyframe stands on its soles: lowest point within a few mm of the floor.
    assert abs(float(probe.lowest(qpos0[None])[0])) < 0.01
    assert float(probe.self_penetration(qpos0[None])[0]) == 0.0
    qpos, _ = _draws(qpos0)
    # Measured 2026-12-14: 92 of 128 ducking starts > 1 cm into the floor, 15 > 5 mm self.
    assert int((probe.lowest(qpos) < -0.01).sum()) > 40
    assert int((probe.self_penetration(qpos) > 0.005).sum()) >= 3


def test_settled_starts_stand_on_the_floor_without_self_contact(stand):
    probe, qpos0 = stand
    qpos, gen = _draws(qpos0)
    before = qpos.clone()
    info = settle_standing_start(qpos, qpos0[7:], CFG, gen, probe, floor_clearance=0.002)
    assert info["redrawn"] >= 3
    assert torch.allclose(probe.lowest(qpos), torch.full((128,), 0.002, dtype=torch.float64),
                          atol=1e-9)
    assert float(probe.self_penetration(qpos).max()) <= 0.002
    # Base x/y and orientation keep their draws; joints change only where redrawn, and
    # every offset stays within the paper's range.
    assert torch.equal(qpos[:, :2], before[:, :2]) and torch.equal(qpos[:, 3:7], before[:, 3:7])
    changed = (qpos[:, 7:] != before[:, 7:]).any(dim=1)
    assert int(changed.sum()) <= info["redrawn"]
    assert float((qpos[:, 7:] - qpos0[7:]).abs().max()) <= CFG.joint_position + 1e-12


def test_without_tries_a_self_intersecting_start_falls_back_to_the_nominal_joints(stand):
    probe, qpos0 = stand
    qpos, gen = _draws(qpos0)
    bad = probe.self_penetration(qpos) > 0.002
    info = settle_standing_start(qpos, qpos0[7:], CFG, gen, probe, tries=0)
    assert info == {"redrawn": 0, "fallback": int(bad.sum())}
    assert torch.equal(qpos[bad, 7:], qpos0[7:].expand(int(bad.sum()), -1))


def test_ducking_resets_use_it(make_ducking_env):
    env = make_ducking_env(num_envs=32, randomize=True)
    probe = env.task.start_probe
    for _ in range(2):
        env.task.reset(env, torch.arange(env.num_envs))
        q = env.backend.qpos.clone()
        assert torch.allclose(probe.lowest(q), torch.full((32,), 0.002, dtype=torch.float64),
                              atol=1e-9)
        assert float(probe.self_penetration(q).max()) <= 0.002
