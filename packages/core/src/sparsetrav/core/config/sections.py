"""One ``--set`` key space for every command: ``env.*``, ``task.*`` and the command's own.

``env.<EnvConfig key>`` (``env.sim.nthread=1``, ``env.curriculum.initial_level=0``) and
``task.<task config key>`` (``task.lidar=false``; a reward term's fields as
``task.rewards.<term>.weight=0``) mean the same in ``train``,
``distill``, ``evaluate``, ``env rollout`` and ``render``; any other key is a field
of the command's own config (``ppo.learning_rate`` of ``train``, ``bc.schedule`` of
``distill``, ``profile.cone`` of ``evaluate``). A run config keeps its env and task
changes as override strings (``env_overrides``, ``task_overrides``) that are applied
when its env is built; :func:`apply_run_overrides` appends the routed ones there and
checks the whole lists against the env and task configs at once, so a typo fails
before anything runs, naming the key, its section and that section's keys.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from typing import Any

from sparsetrav.core.config.overrides import apply_overrides
from sparsetrav.core.config.schema import ConfigError, all_keys, closest

SECTIONS = ("env", "task")


def route(overrides: Iterable[str], sections: Sequence[str] = SECTIONS
          ) -> tuple[list[str], dict[str, list[str]]]:
    """Split ``KEY=VALUE`` strings: ``<section>.rest=V`` go to ``section`` as ``rest=V``,
    the others stay the command's own (in their order)."""
    own: list[str] = []
    routed: dict[str, list[str]] = {s: [] for s in sections}
    for text in overrides:
        head, dot, rest = text.strip().partition(".")
        if dot and head in routed and "=" in rest:
            routed[head].append(rest)
        else:
            own.append(text)
    return own, routed


def check_section(config: Any, overrides: Iterable[str], section: str) -> Any:
    """``config`` with ``overrides`` applied, errors naming keys as ``<section>.key``."""
    return apply_overrides(config, overrides, prefix=f"{section}.")


def apply_own(cfg: Any, overrides: Iterable[str], sections: dict[str, Any]) -> Any:
    """Apply the command's own overrides; an unknown key also lists the sections and, when
    the key is a section's (``sim.nthread`` for ``env.sim.nthread``), suggests that."""
    try:
        return apply_overrides(cfg, overrides)
    except ConfigError as err:
        own_fields = {f.name for f in dataclasses.fields(cfg)}
        if not err.message.startswith("unknown key") or err.key.split(".")[0] in own_fields:
            raise  # a bad value, or a wrong key inside one of the command's own sections
        keys = [f"{name}.{k}" for name, config in sections.items()
                for k in all_keys(type(config))]
        exact = [k for k in keys if k.partition(".")[2] == err.key]
        suggestion = (exact[0] if exact else closest(err.key, [*all_keys(type(cfg)), *keys])
                      or err.suggestion)
        expected = ", ".join([(err.expected or "").removeprefix("one of ")]
                             + [f"{name}.<{type(config).__name__} key>"
                                for name, config in sections.items()])
        raise ConfigError(err.key, err.message, expected="one of " + expected,
                          suggestion=suggestion) from None


def apply_run_overrides(cfg: Any, overrides: Iterable[str], env_config: Any,
                        task_config: Any | None) -> Any:
    """``cfg`` (a config with ``env_overrides`` / ``task_overrides`` fields) with ``overrides``
    applied: ``env.*`` / ``task.*`` appended to those lists, the rest set on ``cfg``.

    The resulting lists (with any given as ``env_overrides=[...]``) are checked against
    ``env_config`` and ``task_config`` (the env's and the task's default configs;
    ``task_config=None`` leaves the task check to the caller, e.g. one per task run).
    """
    sections = {"env": env_config, **({} if task_config is None else {"task": task_config})}
    own, routed = route(overrides)
    cfg = apply_own(cfg, own, sections)
    cfg = dataclasses.replace(cfg, env_overrides=(*cfg.env_overrides, *routed["env"]),
                              task_overrides=(*cfg.task_overrides, *routed["task"]))
    check_section(env_config, cfg.env_overrides, "env")
    if task_config is not None:
        check_section(task_config, cfg.task_overrides, "task")
    return cfg
