"""The curriculum rule is task-config data: the env uses the task's unless a run sets its
own, and ``env.curriculum.<field>`` changes one field of the task's rule."""

from __future__ import annotations

import dataclasses

from sparsetrav.core.config import apply_overrides
from sparsetrav.core.env.curriculum import CurriculumConfig
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv
from sparsetrav.core.plugins import get_registry

FAST = ["task.lidar=false", "task.terrain_variants=2", "env.sim.nthread=1"]


def test_the_default_rule_is_the_step_rule_of_every_task():
    registry = get_registry()
    for name in registry.names("task"):
        assert registry.get("task", name).default_config().curriculum == CurriculumConfig()
    assert EnvConfig().curriculum is None  # the task's


def test_task_and_env_keys_set_the_rule_the_env_runs():
    env = make_env("ducking", 2, [*FAST, "task.curriculum.rule=windowed",
                                  "task.curriculum.window=4", "env.curriculum.window=6"])
    cfg = env.curriculum.cfg
    assert (cfg.rule, cfg.window) == ("windowed", 6)  # the env's field on the task's rule
    assert env.env_cfg.curriculum is cfg and env.curriculum.outcomes.shape == (2, 6)


def test_a_task_config_that_declares_a_rule_is_used_by_a_plain_env():
    spec = get_registry().get("task", "ducking")
    task_cfg = apply_overrides(spec.default_config(), ["lidar=false", "terrain_variants=2"])
    rule = CurriculumConfig(rule="windowed", window=3, initial_level=0.5)
    env = SparsetravEnv(spec.factory(dataclasses.replace(task_cfg, curriculum=rule)),
                        EnvConfig(num_envs=2))
    assert env.curriculum.cfg == rule and env.curriculum.levels.tolist() == [0.5, 0.5]
    off = SparsetravEnv(spec.factory(dataclasses.replace(task_cfg, curriculum=rule)),
                        EnvConfig(num_envs=2, curriculum=CurriculumConfig(enabled=False)))
    assert not off.curriculum.cfg.enabled  # a run's own rule (evaluation) wins
