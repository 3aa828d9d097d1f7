"""One --set key space: env.* / task.* routed to a run config's override lists, checked
against the env and task configs; errors name the key, its section and that section's keys."""

from __future__ import annotations

import pytest

from sparsetrav.core.config import ConfigError
from sparsetrav.core.config.sections import apply_run_overrides, route
from sparsetrav.core.env.factory import default_task_config
from sparsetrav.core.env.vec_env import EnvConfig
from sparsetrav.core.learn.train_config import TrainConfig


def _train(*overrides: str) -> TrainConfig:
    return apply_run_overrides(TrainConfig(task="jump_down"), overrides, EnvConfig(),
                               default_task_config("jump_down"))


def test_route_splits_by_section_and_keeps_the_rest_in_order():
    own, routed = route(["seed=3", "env.sim.nthread=1", "task.lidar=true", "ppo.lam=0.9",
                         "env.curriculum.initial_level=0"])
    assert own == ["seed=3", "ppo.lam=0.9"]
    assert routed == {"env": ["sim.nthread=1", "curriculum.initial_level=0"],
                      "task": ["lidar=true"]}


def test_env_and_task_keys_land_in_the_run_configs_lists():
    cfg = _train("env.sim.nthread=1", "task.terrain_variants=2", "ppo.learning_rate=1e-4")
    assert cfg.env_overrides == ("sim.nthread=1",)
    assert cfg.task_overrides == ("lidar=false", "terrain_variants=2")  # the default kept
    assert cfg.ppo.learning_rate == 1e-4
    assert cfg.env_overrides_for_make_env() == ["task.lidar=false", "task.terrain_variants=2",
                                                "env.sim.nthread=1"]


def test_the_old_list_form_still_works_and_is_checked():
    cfg = _train("env_overrides=[sim.nthread=1]")
    assert cfg.env_overrides == ("sim.nthread=1",)
    with pytest.raises(ConfigError) as err:
        _train("env_overrides=[sim.nthred=1]")
    assert err.value.key == "env.sim.nthred"


def test_an_unknown_env_key_names_its_section_and_lists_that_sections_keys():
    with pytest.raises(ConfigError) as err:
        _train("env.sim.nthred=1")
    message = str(err.value)
    assert err.value.key == "env.sim.nthred"
    assert "unknown key in section env.sim (SimConfig)" in message
    assert "env.sim.nthread" in err.value.expected and "env.sim.backend" in err.value.expected
    assert "num_envs" not in message  # TrainConfig's keys are not the section's
    assert err.value.suggestion == "env.sim.nthread"
    assert "\n" not in message


def test_an_unknown_task_key_lists_the_tasks_keys():
    with pytest.raises(ConfigError) as err:
        _train("task.lidr=false")
    assert "section task (JumpDownConfig)" in str(err.value)
    assert "task.lidar" in err.value.expected and err.value.suggestion == "task.lidar"


def test_a_section_key_without_its_prefix_is_pointed_at_it():
    with pytest.raises(ConfigError) as err:
        _train("sim.nthread=1")
    assert err.value.suggestion == "env.sim.nthread"
    assert "env.<EnvConfig key>" in err.value.expected


def test_a_bad_value_names_the_prefixed_key():
    with pytest.raises(ConfigError) as err:
        _train("env.sim.nthread=many")
    assert err.value.key == "env.sim.nthread" and err.value.expected == "int"
