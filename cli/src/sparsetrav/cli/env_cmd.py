"""``sparsetrav env``: run a registered task's environment."""

from __future__ import annotations

import pathlib

import click

from sparsetrav.cli.registry_options import actuator_model_option, with_actuator_models
from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


@click.group()
def env() -> None:
    """Inspect task environments."""


@env.command("rollout")
@click.argument("task")
@click.option("--num-envs", type=int, default=16, show_default=True)
@click.option("--steps", type=int, default=200, show_default=True)
@click.option("--actions", type=click.Choice(["zero", "random"]), default="zero",
              show_default=True)
@click.option("--teacher", type=click.Path(exists=True, file_okay=False, path_type=pathlib.Path),
              default=None, help="A `sparsetrav train` run folder of TASK: its latest "
              "checkpoint drives the env (overrides --actions).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--video", type=click.Path(path_type=pathlib.Path), default=None,
              help="Write an MP4 of env 0 here (rendered offscreen).")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default="outputs/rollout",
              show_default=True)
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="task.<field>=VALUE or env.<field>=VALUE; repeatable.")
@actuator_model_option
def rollout_cmd(task: str, num_envs: int, steps: int, actions: str,
                teacher: pathlib.Path | None, seed: int, video: pathlib.Path | None,
                out: pathlib.Path, overrides: tuple[str, ...],
                actuator_models: tuple[str, ...] = ()) -> None:
    """Run TASK with zero, random or a teacher's actions; report per-term rewards,
    terminations and the success rate.

    With --teacher, the env is built with the run's own task and env overrides
    (``config.yaml``) before --set, so it sees what the teacher was trained on.
    """
    from sparsetrav.core.env.factory import make_env
    from sparsetrav.core.env.rollout import RolloutConfig, rollout

    try:
        policy, trained = None, []
        if teacher is not None:
            from sparsetrav.core.config import load_yaml
            from sparsetrav.core.learn.train_config import TrainConfig

            run = load_yaml(TrainConfig, teacher / "config.yaml")
            trained = run.env_overrides_for_make_env()
            actions = "policy"
        overrides = with_actuator_models(overrides, actuator_models)
        environment = make_env(task, num_envs, [*trained, *overrides, f"env.seed={seed}"])
        if teacher is not None:
            from sparsetrav.core.learn.distill.phase_teachers import load_teacher

            policy = load_teacher(teacher, environment.get_observations(),
                                  environment.num_actions, phase=task, expect_task=task)
        summary = rollout(environment, RolloutConfig(steps=steps, actions=actions, seed=seed,
                                                     video=video), out, policy=policy)
    except (PluginError, ConfigError, ValueError, FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"{task}: {summary['env_steps_per_s']:.0f} env-steps/s over {num_envs} envs")
    for name, value in summary["reward_terms_mean_per_step"].items():
        click.echo(f"  {name:28s} {value:+.4f}")
    click.echo(f"terminations: {summary['terminations']}")
    rate = summary["success_rate"]
    click.echo(f"episodes: {summary['episodes']}, success "
               + ("n/a (none ended)" if rate is None else f"{rate:.1%}"))
    extra = [summary[k] for k in ("lidar_png", "video") if k in summary]
    click.echo(f"outputs: {out / 'rollout.json'}, {out / 'rewards.png'}"
               + "".join(f", {e}" for e in extra))
