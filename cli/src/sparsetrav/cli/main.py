"""Entry point of the ``sparsetrav`` command."""

from __future__ import annotations

import os

# Offscreen rendering needs the GL backend chosen before mujoco is first imported.
os.environ.setdefault("MUJOCO_GL", "egl")

import importlib.metadata as md

import click

from sparsetrav.cli.ablate_cmd import ablate
from sparsetrav.cli.config_cmd import config
from sparsetrav.cli.demo_cmd import demo, render
from sparsetrav.cli.deploy_cmd import deploy
from sparsetrav.cli.distill_cmd import distill
from sparsetrav.cli.env_cmd import env
from sparsetrav.cli.evaluate_cmd import evaluate
from sparsetrav.cli.lidar_cmd import lidar
from sparsetrav.cli.plugins_cmd import plugins
from sparsetrav.cli.scoreboard_cmd import scoreboard
from sparsetrav.cli.sysid_cmd import sysid
from sparsetrav.cli.train_cmd import train

DISTRIBUTIONS = (
    "sparsetrav-core", "sparsetrav-perception", "sparsetrav-tasks-brachiation",
    "sparsetrav-tasks-ducking", "sparsetrav-hardware-pm01", "sparsetrav-cli",
)
DEPENDENCIES = ("mujoco", "torch", "rsl-rl-lib", "pluggy")


def _version(dist: str) -> str:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return "not installed"


def _print_version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    if not value or ctx.resilient_parsing:
        return
    click.echo(f"sparsetrav {_version('sparsetrav-cli')}")
    for dist in DISTRIBUTIONS + DEPENDENCIES:
        click.echo(f"  {dist:30s} {_version(dist)}")
    ctx.exit()


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True,
              callback=_print_version, help="Show the versions of sparsetrav and its engines.")
def cli() -> None:
    """sparsetrav: perceptive humanoid traversal of sparse 3D structures (PM-01, E1R lidar).

    Every capability comes from a plugin; `sparsetrav plugins` lists what loaded.
    """


cli.add_command(plugins)
cli.add_command(config)
cli.add_command(demo)
cli.add_command(render)
cli.add_command(env)
cli.add_command(lidar)
cli.add_command(train)
cli.add_command(distill)
cli.add_command(evaluate)
cli.add_command(scoreboard)
cli.add_command(ablate)
cli.add_command(deploy)
cli.add_command(sysid)


if __name__ == "__main__":  # pragma: no cover
    cli()
