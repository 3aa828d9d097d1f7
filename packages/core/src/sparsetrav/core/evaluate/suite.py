"""``sparsetrav evaluate POLICY --suite sim2sim``: the paper's sim-to-sim tables.

The tables are parts (:class:`~sparsetrav.core.evaluate.parts.SuitePart`) declared by
the tasks they evaluate (``TaskSpec.suite_part``); each is a set of fixed
configurations run under the
:class:`~sparsetrav.core.evaluate.profile.ValidationProfile`, ``trials`` envs per
configuration (one trial = one env's first episode). Configurations are numbered
across the parts in run order (the number seeds each configuration's env).

The policy is anything with ``reset(num_envs)`` and ``act(obs) -> actions``
(:class:`sparsetrav.core.policy.Policy`). An exported policy's metadata is
checked against each env it runs in and picks its parts from ``metadata.task``.
"""

from __future__ import annotations

import dataclasses
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from sparsetrav.core.config import apply_overrides
from sparsetrav.core.config.sections import apply_run_overrides, check_section
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv
from sparsetrav.core.evaluate.parts import (
    Configuration,
    SuitePart,
    part_settings,
    registered_parts,
    select_parts,
    split_part_overrides,
)
from sparsetrav.core.evaluate.profile import ValidationProfile
from sparsetrav.core.plugins import Registry, TaskSpec, get_registry


@dataclass(frozen=True)
class Sim2SimConfig:
    """What the suite runs."""

    profile: ValidationProfile = field(default_factory=ValidationProfile)
    trials: int = 10
    """Envs (trials) per configuration (paper: 10)."""
    parts: tuple[str, ...] = ()
    """Parts to run (``--part``); empty: every part the task plugins declare."""
    part_overrides: tuple[str, ...] = ()
    """``<part>.<settings field>=value`` changes of the parts' settings (``--set
    traverse.heights=[1.7,1.8]``)."""
    terrain_variants: int = 4
    """Terrain variants per configuration (what the table fixes does not vary among
    them; e.g. bar radius, width, tilt, clutter do)."""
    env_overrides: tuple[str, ...] = ()
    """``env.*`` changes of every configuration's EnvConfig, after the profile's."""
    task_overrides: tuple[str, ...] = ()
    """``task.*`` changes of every configuration's task config, after the suite's."""
    lidar: bool = True
    video: bool = False
    """Render one trial (env 0) per configuration as MP4."""

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise ValueError(f"Sim2SimConfig.trials={self.trials}: need at least 1")


def apply_sim2sim_overrides(cfg: Sim2SimConfig, overrides, registry: Registry | None = None
                            ) -> Sim2SimConfig:
    """``--set`` of the suite: ``env.*`` / ``task.*`` change every configuration's env and
    task (checked against each part's task), ``<part>.*`` a part's settings (checked),
    any other key is a Sim2SimConfig field."""
    registry = registry or get_registry()
    names = {part.name for _, part in registered_parts(registry)}
    overrides = list(overrides)
    own = [o for o in overrides if o.partition(".")[0] in names]
    cfg = apply_run_overrides(cfg, [o for o in overrides if o not in own], EnvConfig(), None)
    cfg = dataclasses.replace(cfg, part_overrides=(*cfg.part_overrides, *own))
    by_part = split_part_overrides(cfg.part_overrides, names)
    for spec, part in select_parts(registry, cfg.parts):
        check_section(spec.default_config(), cfg.task_overrides, "task")
        part_settings(part, by_part.get(part.name, ()))
    return cfg


PolicyFactory = Callable[[SparsetravEnv], object]
"""Builds (or returns) the policy for an env; called once per configuration."""


# -- one configuration ----------------------------------------------------------------------


def _hook_post_physics(env: SparsetravEnv, record: Callable[[SparsetravEnv], None]) -> None:
    """Call ``record(env)`` after the task's ``post_physics`` each step.

    Wrapping the instance's method (not subclassing the task) keeps the suite
    task-agnostic; it runs before terminations and auto-reset, so it sees the
    state of the step an episode ends on.
    """
    original = env.task.post_physics

    def hooked(e) -> None:
        original(e)
        record(e)

    env.task.post_physics = hooked


def run_first_episodes(env: SparsetravEnv, policy, record: Callable[[SparsetravEnv, torch.Tensor],
                                                                    None],
                       video_env: int | None = None) -> dict:
    """Step until every env finished its first episode; ``record(env, active)`` every step.

    Returns ``{"steps": int, "qpos": (T, nq) array of ``video_env`` or None}``.
    """
    active = torch.ones(env.num_envs, dtype=torch.bool)
    frames: list[np.ndarray] = []

    def probe(e) -> None:
        record(e, active.clone())
        if video_env is not None and active[video_env]:
            frames.append(e.backend.qpos[video_env].numpy().copy())

    _hook_post_physics(env, probe)
    check = getattr(policy, "metadata", None)
    if check is not None:
        from sparsetrav.core.policy import check_compatible

        check_compatible(check, env)
    policy.reset(env.num_envs)
    obs = env.get_observations()
    steps = 0
    with torch.no_grad():
        while bool(active.any()) and steps < env.max_episode_length + 1:
            obs, _, done, _ = env.step(policy.act(obs))
            active &= ~done
            steps += 1
    return {"steps": steps, "qpos": np.stack(frames) if frames else None}


def _task_config(registry: Registry, name: str, **changes):
    spec = registry.get("task", name)
    cfg = spec.default_config()
    names = {f.name for f in dataclasses.fields(cfg)}
    unknown = [k for k in changes if k not in names]
    if unknown:
        raise ValueError(f"task {name!r} has no config fields {unknown}: the sim2sim suite "
                         "sets them (lidar, terrain_variants, its part's configuration)")
    return spec, dataclasses.replace(cfg, **changes)


def build_env(registry: Registry, task: str, cfg: Sim2SimConfig, index: int, **changes
              ) -> SparsetravEnv:
    p = cfg.profile
    spec, task_cfg = _task_config(registry, task, lidar=cfg.lidar,
                                  terrain_variants=cfg.terrain_variants,
                                  **(p.task_changes() if cfg.lidar else {}), **changes)
    task_cfg = apply_overrides(task_cfg, cfg.task_overrides, prefix="task.")
    env_cfg = apply_overrides(p.env_config(cfg.trials, index), cfg.env_overrides, prefix="env.")
    env = SparsetravEnv(spec.factory(task_cfg), env_cfg, registry=registry)
    p.apply_to(env)
    return env


def run_configuration(policy_factory: PolicyFactory, cfg: Sim2SimConfig, spec: TaskSpec,
                      part: SuitePart, settings, conf: Configuration, index: int,
                      registry: Registry, video_dir: pathlib.Path | None) -> dict:
    """One row: ``conf`` on the part's task, scored by the part's scorer."""
    if conf.skipped is not None:
        return dict(conf.skipped)
    env = build_env(registry, spec.name, cfg, index, **conf.task_changes)
    scorer = part.scorer(env, settings)
    run = run_first_episodes(env, policy_factory(env), scorer.update,
                             video_env=0 if video_dir is not None else None)
    row = {**conf.head, **scorer.row(), "steps": run["steps"]}
    if video_dir is not None and run["qpos"] is not None:
        row["video"] = _render(env, run["qpos"], video_dir, conf.label)
    return row


def _render(env: SparsetravEnv, qpos: np.ndarray, out_dir: pathlib.Path, stem: str) -> str:
    from sparsetrav.core.render.trace_video import render_qpos_trace

    times = np.arange(len(qpos)) * env.dt
    paths = render_qpos_trace(env.backend.model_of_env(0), times, qpos, out_dir, stem,
                              track_body=int(env.ids.base))
    return str(paths["mp4"])


# -- the suite --------------------------------------------------------------------------------


def run_parts(policy_factory: PolicyFactory, cfg: Sim2SimConfig,
              registry: Registry | None = None, video_dir: pathlib.Path | None = None,
              progress: Callable[[str], None] | None = None) -> dict:
    """Run the configured parts: ``{"settings": {part: fields}, part: [row, ...]}`` with a
    (possibly empty) row list for every declared part."""
    registry = registry or get_registry()
    say = progress or (lambda _msg: None)
    every = registered_parts(registry)
    by_part = split_part_overrides(cfg.part_overrides, [part.name for _, part in every])
    selected = select_parts(registry, cfg.parts)
    settings = {part.name: part_settings(part, by_part.get(part.name, ()))
                for _, part in selected}
    out: dict = {"settings": {k: dataclasses.asdict(v) for k, v in settings.items()},
                 **{part.name: [] for _, part in every}}
    index = 0
    for spec, part in selected:
        for conf in part.configurations(settings[part.name], spec.default_config(),
                                        cfg.trials):
            row = run_configuration(policy_factory, cfg, spec, part, settings[part.name],
                                    conf, index, registry, video_dir)
            index += 1
            out[part.name].append(row)
            say(part.progress(row))
    return out


def run_sim2sim(policy_factory: PolicyFactory, cfg: Sim2SimConfig, out_dir: pathlib.Path | str,
                policy_name: str = "policy", registry: Registry | None = None,
                progress: Callable[[str], None] | None = None) -> dict:
    """Run the configured parts; write JSON, Markdown, PNGs (and MP4s); return the results."""
    from sparsetrav.core.evaluate.report import write_report

    registry = registry or get_registry()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    video_dir = out / "videos" if cfg.video else None
    results: dict = {"suite": "sim2sim", "policy": policy_name,
                     "config": dataclasses.asdict(cfg),
                     **run_parts(policy_factory, cfg, registry, video_dir, progress)}
    parts = [part for _, part in select_parts(registry, cfg.parts)]
    results["files"] = write_report(results, out, parts)
    return results
