"""The GPU check's env: a committed teacher's own training config, moved onto the warp device."""

from __future__ import annotations

import dataclasses
import pathlib

from sparsetrav.core.config import load_yaml
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.train_config import TrainConfig

# The env settings the check owns; a checkpoint's own values for them are replaced.
DEVICE_KEYS = ("sim.backend=", "sim.device=", "sim.cuda_graph=")


def checkpoint_config(checkpoint_dir: pathlib.Path | str) -> TrainConfig:
    """The ``config.yaml`` a committed run folder trained with."""
    return load_yaml(TrainConfig, pathlib.Path(checkpoint_dir) / "config.yaml")


def on_device(cfg: TrainConfig, device: str, cuda_graph: bool, num_envs: int,
              task_overrides: tuple[str, ...] = ()) -> TrainConfig:
    """``cfg`` with ``num_envs`` worlds on the warp backend's ``device``.

    Neither changes what the checkpoint's networks see (observation and action
    layouts come from the task), so a resume from the weights stays valid; the
    CPU-thread setting the committed runs carry (``sim.nthread``) is inert on warp.
    ``task_overrides`` are appended to the config's (the CPU rehearsal shrinks the
    terrain pool with them: a ladder task settles every variant's hanging start at
    build time, ``num_envs`` variants at a time).
    """
    kept = [o for o in cfg.env_overrides if not o.strip().startswith(DEVICE_KEYS)]
    flag = "true" if cuda_graph else "false"
    overrides = (*kept, "sim.backend=warp", f"sim.device={device}", f"sim.cuda_graph={flag}")
    return dataclasses.replace(cfg, num_envs=num_envs, env_overrides=overrides,
                               task_overrides=(*cfg.task_overrides, *task_overrides))


def build_env(cfg: TrainConfig, *extra: str):
    """The env ``sparsetrav train`` builds for ``cfg`` (plus ``task.``/``env.`` overrides)."""
    return make_env(cfg.task, cfg.num_envs,
                    [*cfg.env_overrides_for_make_env(), f"env.seed={cfg.seed}", *extra])
