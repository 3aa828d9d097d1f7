"""Build a registered task's environment from names and ``--set`` overrides.

Overrides are routed by their first segment: ``task.*`` to the task's config
dataclass, ``env.*`` to :class:`EnvConfig` (``env.num_envs``, ``env.sim.nthread``,
``env.randomization.enabled``, ...). The env config starts from the task's curriculum
rule (``TaskConfig.curriculum``), so ``env.curriculum.*`` changes fields of it.
"""

from __future__ import annotations

from collections.abc import Sequence

from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv
from sparsetrav.core.plugins import Registry, get_registry


def split_overrides(overrides: Sequence[str]) -> tuple[list[str], list[str]]:
    task, env = [], []
    for text in overrides:
        head, _, rest = text.partition(".")
        if head == "task" and rest:
            task.append(rest)
        elif head == "env" and rest:
            env.append(rest)
        else:
            raise ConfigError(text.split("=", 1)[0], "overrides start with 'task.' or 'env.'",
                              expected="task.<field>=VALUE or env.<field>=VALUE")
    return task, env


def make_env(task_name: str, num_envs: int | None = None, overrides: Sequence[str] = (),
             registry: Registry | None = None) -> SparsetravEnv:
    registry = registry or get_registry()
    if not task_name:
        raise ValueError(f"no task given: name a registered task (one of "
                         f"{', '.join(registry.names('task'))}), e.g. TrainConfig.task")
    spec = registry.get("task", task_name)
    task_over, env_over = split_overrides(overrides)
    task_cfg = apply_overrides(spec.default_config(), task_over, prefix="task.")
    # env.curriculum.* refine the task's declared curriculum rule.
    env_cfg = apply_overrides(EnvConfig(curriculum=task_cfg.curriculum), env_over, prefix="env.")
    if num_envs is not None:
        env_cfg = apply_overrides(env_cfg, [f"num_envs={num_envs}"], prefix="env.")
    return SparsetravEnv(spec.factory(task_cfg), env_cfg, registry=registry)


def default_task_config(task_name: str, registry: Registry | None = None):
    """The registered task's default config (what ``task.*`` overrides change)."""
    return (registry or get_registry()).get("task", task_name).default_config()
