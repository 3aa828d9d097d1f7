"""Every registered task's observation groups, bit for bit, against a recorded reference.

Each case builds a task's env (2 envs, seed 0, a small terrain pool, critic state on),
drives it with fixed random actions for ``STEPS`` steps and compares every group of
every observation (keys in order, shapes, dtypes, values) with
``data/observation_layouts.pt`` exactly. The cases run the committed teachers' setting
(lidar off), one with the lidar on and one with the critic state off.

Regenerate the reference only for a deliberate change of the observations:
``SPARSETRAV_RECORD_OBS_LAYOUTS=1 pytest tests/core/test_observation_layouts.py``.
"""

from __future__ import annotations

import os
import pathlib

import pytest
import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.plugins import get_registry

REFERENCE = pathlib.Path(__file__).with_name("data") / "observation_layouts.pt"
NUM_ENVS, STEPS = 2, 6
BASE = ("task.lidar=false", "task.terrain_variants=4", "env.seed=0", "env.critic_state=true",
        "env.sim.nthread=1")
CASES = {
    "ducking": ("ducking", ()),
    "jump_up": ("jump_up", ()),
    "brachiate": ("brachiate", ()),
    "jump_down": ("jump_down", ()),
    "traverse": ("traverse", ()),
    "stone_walk": ("stone_walk", ()),
    "jump_up_lidar": ("jump_up", ("task.lidar=true",)),
    "brachiate_no_critic_state": ("brachiate", ("env.critic_state=false",)),
}


def record(case: str) -> list[dict[str, torch.Tensor]]:
    task, extra = CASES[case]
    env = make_env(task, NUM_ENVS, [*BASE, *extra])
    gen = torch.Generator().manual_seed(1)
    frames = [dict(env.get_observations().items())]
    for _ in range(STEPS):
        obs, _, _, _ = env.step(0.3 * torch.randn(NUM_ENVS, env.num_actions, generator=gen))
        frames.append({k: v.clone() for k, v in obs.items()})
    return frames


@pytest.fixture(scope="module")
def reference() -> dict:
    if os.environ.get("SPARSETRAV_RECORD_OBS_LAYOUTS") == "1":
        REFERENCE.parent.mkdir(exist_ok=True)
        torch.save({case: record(case) for case in CASES}, REFERENCE)
    return torch.load(REFERENCE)


@pytest.mark.parametrize("case", list(CASES))
def test_observations_are_bit_identical_to_the_recorded_layout(case, reference):
    if CASES[case][0] not in get_registry().names("task"):
        pytest.skip(f"task {CASES[case][0]!r} not installed (tests/plugins/example_task_plugin)")
    got, want = record(case), reference[case]
    assert len(got) == len(want)
    for step, (g, w) in enumerate(zip(got, want, strict=True)):
        assert list(g) == list(w), f"step {step}: groups added, removed or reordered"
        for name in w:
            assert g[name].dtype == w[name].dtype, (step, name)
            assert g[name].shape == w[name].shape, (step, name)
            assert torch.equal(g[name], w[name]), f"step {step}: group {name!r} changed"
