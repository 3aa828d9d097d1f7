"""``sparsetrav ablate``: controlled comparisons of design choices (the paper's ablations)."""

from __future__ import annotations

import datetime as dt
import pathlib

import click

from sparsetrav.cli.distill_cmd import parse_teachers
from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


@click.group()
def ablate() -> None:
    """Ablations: `ablate encoders` reproduces the encoder / auxiliary-loss table."""


@ablate.command()
@click.option("--teacher", "teachers", multiple=True, metavar="PHASE=RUN", required=True,
              help="Teacher run folder per phase (jump_up, brachiate, jump_down for traverse).")
@click.option("--task", default="traverse", show_default=True)
@click.option("--iterations", type=int, default=200, show_default=True,
              help="Stage-i iterations per student (the shared data budget).")
@click.option("--num-envs", type=int, default=64, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--eval-steps", type=int, default=200, show_default=True,
              help="Control steps of the held-out rollout each student is judged on.")
@click.option("--eval-seed", type=int, default=12345, show_default=True)
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="For every student: env.<EnvConfig key>, task.<task config key> or a "
                   "DistillConfig field, e.g. num_steps_per_env=16.")
@click.option("--runs", type=click.Path(path_type=pathlib.Path), default="runs",
              show_default=True, help="Where the students' run folders go.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default=None,
              help="Folder of the table, JSON and plot [default: RUNS/ablation-<stamp>].")
def encoders(teachers: tuple[str, ...], task: str, iterations: int, num_envs: int, seed: int,
             eval_steps: int, eval_seed: int, overrides: tuple[str, ...], runs: pathlib.Path,
             out: pathlib.Path | None) -> None:
    """Distill AME-2 + aux, AME-2, CNN, MLP and blind students from the same teachers and
    data budget; BC loss per phase and the centerline probe, as the paper's table."""
    from sparsetrav.core.config.sections import apply_run_overrides
    from sparsetrav.core.env.factory import default_task_config
    from sparsetrav.core.env.vec_env import EnvConfig
    from sparsetrav.core.learn.ablation import ablate_encoders
    from sparsetrav.core.learn.distill.distill_config import DistillConfig
    from sparsetrav.core.learn.distill.phase_teachers import TeacherMismatchError

    out = out or runs / f"ablation-{dt.datetime.now():%Y%m%d-%H%M%S}"
    try:
        base = apply_run_overrides(DistillConfig(task=task, teachers=parse_teachers(teachers),
                                                 num_envs=num_envs, seed=seed,
                                                 distill_iterations=iterations),
                                   overrides, EnvConfig(), default_task_config(task))
        result = ablate_encoders(base, runs, out, eval_steps=eval_steps, eval_seed=eval_seed)
    except (TeacherMismatchError, PluginError, ConfigError, ValueError, FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo((out / "ablation.md").read_text())
    click.echo(f"ablation: {out}/ablation.md, ablation.json, ablation.png "
               f"({len(result['variants'])} students)")
