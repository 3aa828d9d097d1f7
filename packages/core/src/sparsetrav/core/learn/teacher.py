"""``sparsetrav train TASK``: a privileged MLP teacher with rsl-rl's PPO.

A run folder holds ``config.yaml`` (the full :class:`TrainConfig`), rsl-rl's
TensorBoard events, ``model_<it>.pt`` checkpoints (policy, critic, optimizer,
observation normalizers, iteration), ``curve.csv`` and ``curve.png``.
``resume`` continues a run from its latest checkpoint up to ``iterations`` in
total (the run's own setting unless given): bit-exact when the checkpoint's
``state_<it>.pt`` is there (see :mod:`sparsetrav.core.learn.curve_runner`).
Under torchrun every process trains one rank (:mod:`sparsetrav.core.learn.distributed`).
"""

from __future__ import annotations

import datetime as dt
import pathlib
import random
import re
import tempfile
import warnings

import numpy as np
import torch

from sparsetrav.core.checkpoints import load_checkpoint
from sparsetrav.core.config import ConfigError, apply_overrides, load_yaml, save_yaml
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.action_space import ActionSpace
from sparsetrav.core.learn.curve_runner import CHECKPOINT_KEYS
from sparsetrav.core.learn.distributed import DistributedCurveRunner, RankInfo, finish, rank_config
from sparsetrav.core.learn.symmetry import check_env as check_symmetry
from sparsetrav.core.learn.train_config import TrainConfig


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def latest_checkpoint(run_dir: pathlib.Path) -> pathlib.Path | None:
    found = [(int(m.group(1)), p) for p in run_dir.glob("model_*.pt")
             if (m := re.fullmatch(r"model_(\d+)\.pt", p.name))]
    return max(found)[1] if found else None


def new_run_dir(root: pathlib.Path, task: str) -> pathlib.Path:
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    root.mkdir(parents=True, exist_ok=True)
    # Runs started within the same second (an ablation's students, scripted sweeps)
    # get a suffix rather than colliding.
    for k in range(1000):
        path = root / (f"{task}-{stamp}" if k == 0 else f"{task}-{stamp}-{k}")
        try:
            path.mkdir(exist_ok=False)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"{root}: 1000 run folders named {task}-{stamp}*; clean up")


def train_teacher(cfg: TrainConfig, runs_root: pathlib.Path = pathlib.Path("runs"),
                  resume: pathlib.Path | None = None, progress: bool = True,
                  total_iterations: int | None = None,
                  resume_overrides: tuple[str, ...] = ()) -> dict:
    """Train (or resume) and return a summary with the run folder and the curve.

    ``total_iterations`` (resume only) replaces the run's planned total;
    ``resume_overrides`` (resume only) change PPO settings of the saved config
    (``ppo.learning_rate=1e-4``), the only fields that may change without changing
    what the checkpoint's networks see; the run's ``config.yaml`` records them. Under
    torchrun, only rank 0 creates and writes the run folder; the summary says
    which rank returned it.
    """
    info = RankInfo.from_environ()
    if resume is not None:
        run_dir = pathlib.Path(resume)
        saved = load_yaml(TrainConfig, run_dir / "config.yaml")
        cfg = type(cfg)(**{**saved.__dict__,
                           "iterations": total_iterations or saved.iterations})
        cfg = apply_resume_overrides(cfg, resume_overrides, run_dir)
        checkpoint = latest_checkpoint(run_dir)
        if checkpoint is None:
            raise FileNotFoundError(f"--resume {run_dir}: no model_<it>.pt checkpoint in it")
        # A bad file fails here, naming itself, before any env is built.
        load_checkpoint(checkpoint, keys=CHECKPOINT_KEYS)
    elif info.is_main:
        run_dir, checkpoint = new_run_dir(pathlib.Path(runs_root), cfg.task), None
    else:
        run_dir, checkpoint = None, None
    with tempfile.TemporaryDirectory(prefix=f"sparsetrav-rank{info.rank}-") as scratch:
        if info.is_main:
            save_yaml(cfg, run_dir / "config.yaml")  # the base seed: ranks derive theirs
            log_dir = run_dir
        else:
            # rsl-rl writes nothing on other ranks; the curve rows they log go here.
            log_dir = pathlib.Path(scratch)
        try:
            return _train(rank_config(cfg, info), info, run_dir, log_dir, checkpoint,
                          progress and info.is_main)
        finally:
            finish(info)


# TrainConfig sections a resume may change: PPO settings, the std bounds and the symmetry
# augmentation (none changes what the networks see).
RESUMABLE = ("ppo.", "exploration.", "symmetry.")


def apply_resume_overrides(cfg: TrainConfig, overrides: tuple[str, ...],
                           run_dir: pathlib.Path) -> TrainConfig:
    """``cfg`` with ``ppo.*``, ``exploration.*`` and ``symmetry.*`` overrides applied (none
    changes what the checkpoint's networks see); any other field is refused, naming it."""
    others = [o for o in overrides if not o.strip().startswith(RESUMABLE)]
    if others:
        raise ConfigError(others[0].partition("=")[0].strip(),
                          "only ppo.*, exploration.* and symmetry.* fields may change on --resume "
                          "(the checkpoint's networks and env state were built from the rest); "
                          f"start a new run, or edit {run_dir / 'config.yaml'} knowingly")
    return apply_overrides(cfg, overrides) if overrides else cfg


def _train(cfg: TrainConfig, info: RankInfo, run_dir: pathlib.Path | None,
           log_dir: pathlib.Path, checkpoint: pathlib.Path | None, progress: bool) -> dict:
    seed_everything(cfg.seed)
    env = make_env(cfg.task, cfg.num_envs,
                   [*cfg.env_overrides_for_make_env(), f"env.seed={cfg.seed}"])
    if env.device.type == "cuda":
        torch.cuda.set_device(env.device)  # bare "cuda" tensors of this rank go to its GPU
    if cfg.symmetry.enabled:
        check_symmetry(env)  # a task without a mirror fails here, before any rollout
    if info.is_main:
        ActionSpace.of_env(env).save(run_dir)
    # The policy learns on the env's device: observations never cross the bus.
    runner = DistributedCurveRunner(env, cfg.rsl_rl(), log_dir=str(log_dir),
                                    iterations=cfg.iterations, device=str(env.device),
                                    progress=progress)
    exact = None
    if checkpoint is not None:
        if info.is_main:
            exact = runner.restore(checkpoint)
        else:
            # Rank 0's state file holds rank 0's envs only: other ranks go on from the
            # weights with fresh episodes of their own seed.
            runner.load(str(checkpoint), map_location=str(env.device))
            runner.current_learning_iteration += 1
        if not exact and info.is_main:
            warnings.warn(f"{checkpoint} has no state file beside it: resuming from the "
                          "weights with fresh episodes (not bit-exact)", stacklevel=3)
        exact = exact and not info.distributed
    remaining = cfg.iterations - runner.current_learning_iteration
    if remaining <= 0:
        raise ValueError(f"--resume {run_dir}: the run already did {cfg.iterations} "
                         "iterations; pass --iterations N (the new total) to go on")
    interrupted = False
    try:
        runner.learn(num_learning_iterations=remaining)
    except KeyboardInterrupt:
        # Ctrl-C (or `timeout -s INT`): the CSVs are on disk and the latest checkpoint
        # stays the newest model_<it>.pt; draw the pictures the finished run would have.
        interrupted = True
    runner.bar.close()
    summary = {"rank": info.rank, "world_size": info.world_size, "seed": cfg.seed,
               "device": str(env.device), "run_dir": str(run_dir) if run_dir else None,
               "iterations": len(runner.curve), "last": runner.curve[-1] if runner.curve else {},
               "exact_resume": exact, "interrupted": interrupted}
    if not info.is_main:
        return summary
    from sparsetrav.core.learn.plots import plot_curve, plot_terms

    png = plot_curve(runner.curve, run_dir / "curve.png", f"{cfg.task} teacher (PPO)")
    terms = plot_terms(runner.logger.term_rows, run_dir / "terms.png",
                       f"{cfg.task} teacher: reward terms, terminations, action noise")
    return {**summary, "curve_png": str(png), "terms_png": str(terms) if terms else None,
            "checkpoint": str(latest_checkpoint(run_dir))}
