"""``sparsetrav evaluate RUN --suite levels``: a teacher's success at fixed curriculum levels.

For a ``sparsetrav train`` run folder (``config.yaml`` + ``model_<it>.pt``, e.g.
``checkpoints/<task>``), its latest checkpoint's mean actions run ``episodes``
envs for one episode each at every level of ``levels``:

* the env is the run's own (its ``task_overrides`` / ``env_overrides``, so a
  privileged teacher trained without lidar runs without it), with the
  curriculum frozen at the level (``initial_level``, no promotion or demotion):
  terrain variants, starts, goal distance and the balance assist (none from
  its ``fade_level``, 0.5) all follow the level as in training;
* one episode per env and a step cap of the episode length + 1, so every
  episode ends (failure or time-out) and the count is exact: no unfinished
  episode is dropped or half-counted;
* success and terminations per :mod:`~sparsetrav.core.evaluate.teacher_scoring`
  (the sim-to-sim suite's definitions), 95 % Clopper-Pearson intervals
  (:mod:`~sparsetrav.core.evaluate.binomial`).

With ``validation``, level 1 runs once more under the
:class:`~sparsetrav.core.evaluate.profile.ValidationProfile` (the sim-to-sim
physics, held-out randomization and, for a task with lidar, the validation
lidar model); its curriculum is off, i.e. level 1.

Seeds: training-profile level i uses ``env.seed = seed + i``; the validation
row the profile's seed.
"""

from __future__ import annotations

import dataclasses
import pathlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import torch

from sparsetrav.core.config import apply_overrides, load_yaml
from sparsetrav.core.env.factory import make_env, split_overrides
from sparsetrav.core.env.vec_env import SparsetravEnv
from sparsetrav.core.evaluate.binomial import METHOD, clopper_pearson
from sparsetrav.core.evaluate.profile import ValidationProfile
from sparsetrav.core.evaluate.suite import run_first_episodes
from sparsetrav.core.evaluate.teacher_scoring import FirstEpisodeRecorder, task_success
from sparsetrav.core.plugins import Registry, get_registry

DEFAULT_LEVELS = (0.0, 0.25, 0.5, 0.75, 1.0)


@dataclass(frozen=True)
class LevelsConfig:
    levels: tuple[float, ...] = DEFAULT_LEVELS
    """Curriculum levels in [0, 1], each run with the training profile."""
    episodes: int = 128
    """Episodes per level (= envs, one episode each)."""
    validation: bool = True
    """Also run level 1 under the validation profile."""
    seed: int = 0
    nthread: int = 1
    """Simulation threads per env."""
    overrides: tuple[str, ...] = ()
    """``task.<field>=VALUE`` / ``env.<field>=VALUE`` applied after the run's own."""
    profile: ValidationProfile = field(default_factory=ValidationProfile)

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ValueError(f"levels: episodes={self.episodes}: need at least 1")
        bad = [v for v in self.levels if not 0.0 <= v <= 1.0]
        if bad or not self.levels:
            raise ValueError(f"levels: {list(self.levels)}: need one or more levels in [0, 1]")


class MeanActions:
    """A teacher model as a suite policy: ``reset`` is a no-op, ``act`` its mean action."""

    def __init__(self, model) -> None:
        self.model = model

    def reset(self, num_envs: int) -> None:
        del num_envs

    def act(self, obs):
        return self.model(obs)


def level_overrides(level: float) -> list[str]:
    """Overrides that freeze every env's curriculum at ``level``."""
    return ["env.curriculum.enabled=true", f"env.curriculum.initial_level={level}",
            "env.curriculum.step_up=0", "env.curriculum.step_down=0"]


def _validation_env(task: str, trained: list[str], cfg: LevelsConfig, registry: Registry
                    ) -> SparsetravEnv:
    task_over, env_over = split_overrides([*trained, *cfg.overrides])
    spec = registry.get("task", task)
    task_cfg = apply_overrides(spec.default_config(), task_over)
    if task_cfg.lidar:
        task_cfg = dataclasses.replace(task_cfg, **cfg.profile.task_changes())
    profile = dataclasses.replace(cfg.profile, nthread=cfg.nthread)
    # The run's env overrides (e.g. sim.nthread) come first, the profile's physics win.
    own = [o for o in env_over if not o.startswith(("sim.", "randomization.", "curriculum."))]
    env_cfg = apply_overrides(profile.env_config(cfg.episodes), own)
    env = SparsetravEnv(spec.factory(task_cfg), env_cfg, registry=registry)
    profile.apply_to(env)
    return env


def run_level(env: SparsetravEnv, run_dir: pathlib.Path, task: str) -> dict:
    """One row: every env's first episode under the teacher's mean actions."""
    from sparsetrav.core.learn.distill.phase_teachers import load_teacher

    model = load_teacher(run_dir, env.get_observations(), env.num_actions, phase=task,
                         expect_task=task)
    recorder = FirstEpisodeRecorder(env)
    start = time.perf_counter()
    run = run_first_episodes(env, MeanActions(model), recorder.record)
    row = recorder.summary()
    if row["unfinished"]:
        raise RuntimeError(f"levels: {row['unfinished']} episodes of {task} still ran after "
                           f"{run['steps']} steps (the cap is the episode length + 1)")
    del row["unfinished"]
    lo, hi = clopper_pearson(row["successes"], row["episodes"])
    return {**row, "rate": row["successes"] / row["episodes"], "ci95": [lo, hi],
            "steps": run["steps"], "wall_s": round(time.perf_counter() - start, 1)}


def run_levels(run_dir: pathlib.Path | str, cfg: LevelsConfig, out_dir: pathlib.Path | str,
               registry: Registry | None = None,
               progress: Callable[[str], None] | None = None) -> dict:
    """Run every level (and the validation row); write levels.json / .md / .png."""
    from sparsetrav.core.evaluate.levels_report import write_levels_report
    from sparsetrav.core.learn.teacher import latest_checkpoint
    from sparsetrav.core.learn.train_config import TrainConfig

    run_dir = pathlib.Path(run_dir)
    if not (run_dir / "config.yaml").is_file():
        raise FileNotFoundError(f"{run_dir}: no config.yaml (not a `sparsetrav train` run "
                                "folder)")
    checkpoint = latest_checkpoint(run_dir)
    if checkpoint is None:
        raise FileNotFoundError(f"{run_dir}: no model_<it>.pt")
    train = load_yaml(TrainConfig, run_dir / "config.yaml")
    task, trained = train.task, train.env_overrides_for_make_env()
    registry = registry or get_registry()
    success = task_success(task, registry)
    say = progress or (lambda _msg: None)
    torch.set_num_threads(1)  # a policy MLP forward; the threads go to the simulation
    rows = []
    for i, level in enumerate(cfg.levels):
        env = make_env(task, cfg.episodes,
                       [*trained, *level_overrides(level), f"env.seed={cfg.seed + i}",
                        f"env.sim.nthread={cfg.nthread}", *cfg.overrides], registry=registry)
        rows.append({"level": level, "profile": "training", **run_level(env, run_dir, task)})
        say(_line(task, rows[-1]))
    if cfg.validation:
        env = _validation_env(task, trained, cfg, registry)
        rows.append({"level": 1.0, "profile": "validation", **run_level(env, run_dir, task)})
        say(_line(task, rows[-1]))
    results = {"task": task, "checkpoint": str(checkpoint), "run": str(run_dir),
               "success": success.description, "ci_method": METHOD,
               "actions": "mean", "episodes_per_level": cfg.episodes, "seed": cfg.seed,
               "overrides": [*trained, *cfg.overrides], "levels": rows}
    results["files"] = write_levels_report(results, pathlib.Path(out_dir))
    return results


def _line(task: str, row: dict) -> str:
    lo, hi = row["ci95"]
    return (f"{task} level {row['level']:g} ({row['profile']}): {row['successes']}/"
            f"{row['episodes']} = {100 * row['rate']:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}], "
            f"{row['terminations']}, {row['wall_s']} s")
