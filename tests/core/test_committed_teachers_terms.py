"""The committed teachers under default settings: per-term reward sums of a short rollout
match the values recorded before the learning machinery of issue #20 was added.

Each ``checkpoints/<task>`` run is rebuilt from its ``config.yaml`` (task and env
overrides), driven by its latest checkpoint's mean action for ``STEPS`` steps of
``NUM_ENVS`` envs from seed 0, and every reward term's sum over envs and steps is
compared with ``data/committed_teacher_terms.json``. New config fields must default
to what these teachers were trained with, so any drift here is a behaviour change.

Regenerate the reference only for a deliberate change of the default behaviour:
``SPARSETRAV_RECORD_TEACHER_TERMS=1 pytest tests/core/test_committed_teachers_terms.py``.
"""

from __future__ import annotations

import json
import os
import pathlib

import pytest
import torch

from sparsetrav.core.config import load_yaml
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.distill.phase_teachers import load_teacher
from sparsetrav.core.learn.train_config import TrainConfig

ROOT = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = pathlib.Path(__file__).with_name("data") / "committed_teacher_terms.json"
TASKS = ("jump_up", "brachiate", "jump_down", "ducking")
NUM_ENVS, STEPS = 4, 50
# Fewer terrain variants than the runs' 32 keep the scene build short; the rest of each
# env is the run's own config.
SPEED = ("task.terrain_variants=8",)


def term_sums(task: str) -> dict[str, float]:
    run_dir = ROOT / "checkpoints" / task
    run = load_yaml(TrainConfig, run_dir / "config.yaml")
    env = make_env(task, NUM_ENVS, [*run.env_overrides_for_make_env(), *SPEED, "env.seed=0"])
    policy = load_teacher(run_dir, env.get_observations(), env.num_actions, phase=task,
                          expect_task=task)
    obs = env.get_observations()
    sums = torch.zeros(len(env.rewards.names), dtype=torch.float64)
    for _ in range(STEPS):
        with torch.inference_mode():
            actions = policy(obs)
        obs, _, _, _ = env.step(actions)
        sums += env.rewards.step_terms.sum(dim=0).double()
    return dict(zip(env.rewards.names, sums.tolist(), strict=True))


@pytest.fixture(scope="module")
def reference() -> dict:
    if os.environ.get("SPARSETRAV_RECORD_TEACHER_TERMS") == "1":
        REFERENCE.parent.mkdir(exist_ok=True)
        REFERENCE.write_text(json.dumps({t: term_sums(t) for t in TASKS}, indent=1) + "\n")
    return json.loads(REFERENCE.read_text())


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_default_settings_pay_the_committed_teachers_what_they_were_trained_on(task, reference):
    got = term_sums(task)
    want = reference[task]
    assert list(got) == list(want), "reward terms added, removed or reordered by default"
    for name, value in want.items():
        assert got[name] == pytest.approx(value, rel=1e-6, abs=1e-6), name
