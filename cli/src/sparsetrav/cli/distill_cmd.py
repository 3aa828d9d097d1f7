"""``sparsetrav distill``: the phase teachers into one lidar student (three stages)."""

from __future__ import annotations

import pathlib

import click

from sparsetrav.cli.registry_options import (
    RegisteredChoice,
    actuator_model_option,
    with_actuator_models,
)
from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


def parse_teachers(items: tuple[str, ...]) -> dict[str, str]:
    teachers: dict[str, str] = {}
    for item in items:
        phase, sep, run = item.partition("=")
        if not sep or not phase or not run:
            raise click.BadParameter(f"{item!r}: expected PHASE=RUN_DIR, e.g. "
                                     "jump_up=runs/jump_up-20260101-000000", param_hint="--teacher")
        if phase in teachers:
            raise click.BadParameter(f"phase {phase!r} given twice", param_hint="--teacher")
        teachers[phase] = run
    return teachers


def export_student_of_run(run) -> dict:
    """Export the final student next to its run (ONNX, TorchScript, metadata.json)."""
    from sparsetrav.perception.export import export_student

    out = run.run_dir / "export"
    export_student(run.student, run.env, out)
    return {"export": str(out)}


@click.command()
@click.option("--teacher", "teachers", multiple=True, metavar="PHASE=RUN", required=True,
              help="Teacher run folder of a phase (repeat per phase): jump_up, brachiate, "
                   "jump_down for traverse; ducking=RUN for ducking.")
@click.option("--task", default="traverse", show_default=True,
              help="Student task: traverse (3 phases) or ducking.")
@click.option("--encoder", type=RegisteredChoice("encoder"), default="ame2",
              show_default=True, help="Lidar encoder of the student (a registered encoder).")
@actuator_model_option
@click.option("--aux-centerline/--no-aux-centerline", default=None,
              help="Centerline auxiliary loss [default: as the task's plugin declares "
                   "(StudentRecipe.aux_centerline: on for traverse), off otherwise].")
@click.option("--num-envs", type=int, default=64, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="env.<EnvConfig key> (env.sim.nthread=1), task.<task config key> "
                   "(task.terrain_variants=8) or a DistillConfig field (distill_iterations=500, "
                   "bc.schedule=exponential, ppo.learning_rate=3e-5). Repeatable.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default="runs",
              show_default=True, help="Where the run folder goes.")
def distill(teachers: tuple[str, ...], task: str, encoder: str, actuator_models: tuple[str, ...],
            aux_centerline: bool | None, num_envs: int, seed: int, overrides: tuple[str, ...],
            out: pathlib.Path) -> None:
    """Distill privileged teachers into the perceptive student: DAgger BC, critic warmup,
    regularized PPO (checkpoints, curve.csv)."""
    from sparsetrav.core.config.sections import apply_run_overrides
    from sparsetrav.core.env.factory import default_task_config
    from sparsetrav.core.env.vec_env import EnvConfig
    from sparsetrav.core.learn.distill.distill_config import DistillConfig
    from sparsetrav.core.learn.distill.phase_teachers import TeacherMismatchError
    from sparsetrav.core.learn.distill.runner import distill as run_distill

    if aux_centerline is None:
        from sparsetrav.core.learn.distill.phase_teachers import student_recipe

        try:
            recipe = student_recipe(task)
        except PluginError as exc:
            raise click.ClickException(str(exc)) from exc
        aux_centerline = recipe is not None and recipe.aux_centerline
    try:
        cfg = apply_run_overrides(DistillConfig(task=task, teachers=parse_teachers(teachers),
                                                encoder=encoder, aux_centerline=aux_centerline,
                                                num_envs=num_envs, seed=seed),
                                  with_actuator_models(overrides, actuator_models), EnvConfig(),
                                  default_task_config(task))
        summary = run_distill(cfg, out, on_finish=export_student_of_run)
    except (TeacherMismatchError, PluginError, ConfigError, ValueError, FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    last = summary["last"]
    bc = ", ".join(f"{p} {last.get(f'bc_{p}', float('nan')):.4g}" for p in summary["phases"])
    click.echo(f"{task}: {summary['iterations']} iterations; last stage {last.get('stage')}, "
               f"BC loss per phase: {bc}; mean reward "
               f"{last.get('mean_reward', float('nan')):.2f}")
    if "export" in summary:
        click.echo(f"exported: {summary['export']} (sparsetrav evaluate {summary['export']})")
    click.echo(f"run: {summary['run_dir']} (checkpoint {summary['checkpoint']}, "
               f"curve {summary['curve']})")
