"""``sparsetrav deploy POLICY`` (run a student on a robot) and ``sparsetrav deploy sim-robot``."""

from __future__ import annotations

import datetime
import json
import logging
import pathlib

import click

from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


class _DeployGroup(click.Group):
    """``deploy POLICY ...`` runs a policy; ``deploy sim-robot ...`` is a subcommand."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


@click.group(cls=_DeployGroup)
def deploy() -> None:
    """Deploy an exported student to the PM-01, or serve a simulated PM-01.

    \b
    sparsetrav deploy POLICY --transport sim|udp [options]   run POLICY (see `deploy run -h`)
    sparsetrav deploy sim-robot [options]                    the MuJoCo PM-01 over UDP
    """


@deploy.command("run")
@click.argument("policy", type=click.Path(exists=True, path_type=pathlib.Path))
@click.option("--transport", default="sim", show_default=True,
              help="Registered deploy transport: sim (MuJoCo in-process) or udp.")
@click.option("--format", "fmt", type=click.Choice(("onnx", "torchscript")), default=None,
              help="Which exported file to run [default: ONNX].")
@click.option("--host", default="127.0.0.1", show_default=True, help="udp: robot address.")
@click.option("--port", type=int, default=None, help="udp: robot port [default: 47110].")
@click.option("--scene", default="hanging", show_default=True, help="sim: built-in scene.")
@click.option("--terrain", default=None, help="sim: registered terrain added to the scene.")
@click.option("--duration", type=float, default=None,
              help="Seconds to run [default: until Ctrl-C].")
@click.option("--realtime/--no-realtime", default=True, show_default=True,
              help="Pace ticks by the wall clock (--no-realtime: lock-step, sim only).")
@click.option("--autostart", is_flag=True, help="Start the policy at the first tick.")
@click.option("--goal", nargs=2, type=float, default=(0.0, 0.0), show_default=True,
              help="Initial goal X Y in the odometry frame [m].")
@click.option("--at", "schedule", multiple=True, metavar="SECONDS=COMMAND",
              help="Scheduled operator command, e.g. --at 0=start --at '4=goal 1.2 0' "
                   "--at 6=trigger. Repeatable.")
@click.option("--stdin/--no-stdin", default=True, show_default=True,
              help="Read operator commands (start, stop, goal X Y, trigger) from stdin.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default=None,
              help="Log folder (bag/, events.jsonl, summary.json) [default: runs/deploy/<stamp>].")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="RuntimeConfig field, e.g. supervisor.deadline_s=0.008 or "
                   "supervisor.min_battery_v=36. Repeatable.")
def run(policy: pathlib.Path, transport: str, fmt: str | None, host: str, port: int | None,
        scene: str, terrain: str | None, duration: float | None, realtime: bool,
        autostart: bool, goal: tuple[float, float], schedule: tuple[str, ...], stdin: bool,
        out: pathlib.Path | None, overrides: tuple[str, ...]) -> None:
    """Run POLICY (an exported student folder or file) on a robot through TRANSPORT.

    The metadata is checked against the robot config first (joint order, gains,
    default pose, rate, observation and lidar layout); a mismatch is refused.
    Every run writes a rosbag2/MCAP log; faults put the robot in damping.
    """
    from sparsetrav.core.config import apply_overrides
    from sparsetrav.core.policy import MetadataError
    from sparsetrav.hardware.pm01.deploy.operator import parse_schedule
    from sparsetrav.hardware.pm01.deploy.runtime import RuntimeConfig
    from sparsetrav.hardware.pm01.deploy.session import run_deploy
    from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobotConfig
    from sparsetrav.hardware.pm01.deploy.udp import DEFAULT_PORT, UdpConfig

    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        cfg = apply_overrides(RuntimeConfig(realtime=realtime, autostart=autostart,
                                            goal_xy=tuple(goal)), overrides)
        link = {"sim": SimRobotConfig(scene=scene, terrain=terrain),
                "udp": UdpConfig(host=host, port=port or DEFAULT_PORT)}.get(transport)
        out = out or pathlib.Path("runs") / "deploy" / datetime.datetime.now().strftime(
            "%Y%m%d-%H%M%S")
        summary = run_deploy(policy, out, transport=transport, transport_config=link,
                             runtime=cfg, duration_s=duration, policy_format=fmt,
                             schedule=parse_schedule(schedule), stdin=stdin)
    except (PluginError, ConfigError, MetadataError, ValueError, TimeoutError,
            FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(json.dumps(summary, indent=2))


@deploy.command("sim-robot")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to serve on.")
@click.option("--port", type=int, default=None, help="UDP port [default: 47110].")
@click.option("--scene", default="hanging", show_default=True, help="Built-in scene.")
@click.option("--terrain", default=None, help="Registered terrain added to the scene.")
@click.option("--lidar-sensor", default="e1r-clean", show_default=True,
              help="Registered lidar sensor (noise model): e1r-clean, e1r, e1r-validation.")
@click.option("--lidar-grid", type=click.Choice(("decimated", "native")), default="decimated",
              show_default=True, help="Frames sent: 36x48 decimated or 144x192 native.")
@click.option("--duration", type=float, default=None,
              help="Seconds of real time to serve [default: until the client says BYE].")
@click.option("--state-every", type=int, default=1, show_default=True,
              help="Physics steps (5 ms) per STATE message.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="SimServerConfig field, e.g. command_timeout_s=0.2. Repeatable.")
def sim_robot(host: str, port: int | None, scene: str, terrain: str | None, lidar_sensor: str,
              lidar_grid: str, duration: float | None, state_every: int,
              overrides: tuple[str, ...]) -> None:
    """Serve the MuJoCo PM-01 at real time over the deploy UDP protocol, lidar included."""
    from sparsetrav.core.config import apply_overrides
    from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobotConfig
    from sparsetrav.hardware.pm01.deploy.sim_server import SimRobotServer, SimServerConfig
    from sparsetrav.hardware.pm01.deploy.udp import DEFAULT_PORT

    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    try:
        robot = SimRobotConfig(scene=scene, terrain=terrain, lidar_sensor=lidar_sensor,
                               lidar_grid=lidar_grid)
        cfg = apply_overrides(SimServerConfig(robot=robot, host=host, port=port or DEFAULT_PORT,
                                              state_every=state_every), overrides)
        server = SimRobotServer(cfg)
    except (PluginError, ConfigError, ValueError, OSError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"sim-robot: {cfg.robot.robot} in {scene!r} on udp://{server.address[0]}:"
               f"{server.address[1]} (Ctrl-C to stop)", err=True)
    stats = server.serve(duration_s=duration, until_bye=duration is None)
    click.echo(json.dumps(stats))
