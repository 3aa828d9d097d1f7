"""``sparsetrav train``: privileged teachers with rsl-rl's PPO."""

from __future__ import annotations

import dataclasses
import pathlib

import click

from sparsetrav.cli.registry_options import actuator_model_option, with_actuator_models
from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


@click.command()
@click.argument("task")
@click.option("--num-envs", type=int, default=256, show_default=True)
@click.option("--iterations", type=int, default=None,
              help="PPO iterations in total (each: num_steps_per_env steps of every env, then "
                   "updates). Default 100; with --resume, the run's own total.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--resume", type=click.Path(exists=True, file_okay=False, path_type=pathlib.Path),
              default=None, help="A run folder to continue from its latest checkpoint.")
@click.option("--runs", type=click.Path(path_type=pathlib.Path), default="runs",
              show_default=True, help="Where new run folders go.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="env.<EnvConfig key> (env.sim.nthread=1), task.<task config key> "
                   "(task.episode_length_s=8) or a TrainConfig field (ppo.learning_rate=3e-4). "
                   "Repeatable. With "
                   "--resume, only ppo.*, exploration.* and symmetry.* fields (e.g. a new "
                   "learning rate).")
@click.option("--model-extension", type=click.Path(dir_okay=False, path_type=pathlib.Path),
              default=None, help="A `sparsetrav sysid` fitted.yaml applied to the simulator.")
@click.option("--config", "config_path", type=click.Path(exists=True, dir_okay=False,
                                                         path_type=pathlib.Path),
              default=None, help="A TrainConfig YAML as the base of a new run, e.g. a preset "
              "in configs/train/; --num-envs, --iterations, --seed and --set apply on top.")
@actuator_model_option
def train(task: str, num_envs: int, iterations: int | None, seed: int, resume: pathlib.Path | None,
          runs: pathlib.Path, overrides: tuple[str, ...],
          model_extension: pathlib.Path | None = None,
          config_path: pathlib.Path | None = None,
          actuator_models: tuple[str, ...] = ()) -> None:
    """Train a privileged teacher for TASK (rsl-rl PPO; TensorBoard logs, checkpoints, curve).

    --resume RUN continues a killed or finished run from its latest checkpoint;
    with the state file saved beside it, bit-exactly as if never interrupted.

    Multi-GPU: torchrun --nproc_per_node=N --no-python sparsetrav train TASK
    --set env.sim.backend=warp --set env.sim.device=cuda:0 runs one rank per GPU
    (cuda:LOCAL_RANK, seed + RANK, --num-envs per GPU); rank 0 writes the run.
    """
    from sparsetrav.core.config.sections import apply_run_overrides
    from sparsetrav.core.env.factory import default_task_config
    from sparsetrav.core.env.vec_env import EnvConfig
    from sparsetrav.core.learn.teacher import train_teacher
    from sparsetrav.core.learn.train_config import TrainConfig, load_train_config

    overrides = with_actuator_models(overrides, actuator_models)
    try:
        if config_path is not None and resume is not None:
            raise click.UsageError("--config starts a new run; --resume goes on with the "
                                   "run's own config.yaml")
        base = TrainConfig() if config_path is None else load_train_config(config_path, task)
        cfg = apply_run_overrides(dataclasses.replace(base, task=task, num_envs=num_envs,
                                                      iterations=iterations or 100, seed=seed),
                                  overrides, EnvConfig(), default_task_config(task))
        if model_extension is not None:
            from sparsetrav.core.sysid.extension import load_extension

            load_extension(model_extension)  # fail before training starts, naming the problem
            cfg = dataclasses.replace(cfg, env_overrides=(
                *cfg.env_overrides, f"model_extension={model_extension}"))
        summary = train_teacher(cfg, runs, resume=resume, total_iterations=iterations,
                                resume_overrides=overrides if resume is not None else ())
    except (PluginError, ConfigError, ValueError, FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    if summary.get("rank", 0) != 0:
        return  # rank 0 reports the run
    last = summary["last"]
    click.echo(f"{task}: {summary['iterations']} iterations, {last.get('env_steps', 0)} env "
               f"steps, mean reward {last.get('mean_reward', float('nan')):.2f}, "
               f"curriculum {last.get('curriculum_level', float('nan')):.2f}")
    click.echo(f"run: {summary['run_dir']} (checkpoint {summary['checkpoint']}, "
               f"curve {summary['curve_png']})")
    if summary.get("interrupted"):
        click.echo(f"interrupted: go on with `sparsetrav train {task} --resume "
                   f"{summary['run_dir']}` (from the checkpoint above)")
        raise SystemExit(130)
