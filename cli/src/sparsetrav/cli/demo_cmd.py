"""``sparsetrav demo`` and ``sparsetrav render``: offscreen runs of the built-in scenes."""

from __future__ import annotations

import json
import pathlib

import click

from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError


def _fail(exc: Exception) -> click.ClickException:
    return click.ClickException(str(exc))


@click.command()
@click.option("--out", type=click.Path(path_type=pathlib.Path), default="outputs/demo",
              show_default=True, help="Output folder.")
@click.option("--robot", default="pm01", show_default=True)
@click.option("--seconds", type=float, default=5.0, show_default=True,
              help="Duration of each hold [s].")
@click.option("--no-render", is_flag=True, help="Skip PNG/MP4/plots (numbers only).")
@click.option("--rollout-steps", type=int, default=100, show_default=True,
              help="Control steps of the brachiate env rollout (0 skips it).")
@click.option("--pipeline/--no-pipeline", default=True, show_default=True,
              help="Run the learning pipeline at smoke scale: teachers -> distill -> export "
                   "-> evaluate.")
def demo(out: pathlib.Path, robot: str, seconds: float, no_render: bool,
         rollout_steps: int, pipeline: bool) -> None:
    """Run the main job on its built-in defaults and say where the outputs went.

    Stages: the robot at its limits (holds under PD, rendered), lidar snapshots of
    the built-in scenes, a rollout of the brachiate task env, then the paper's
    pipeline at SMOKE SCALE (four teachers briefly, two students distilled and
    exported, sim2sim evaluation): it shows every stage and artefact, not trained
    policies.
    """
    from sparsetrav.core.demo import DemoConfig, run_demo

    try:
        summary = run_demo(DemoConfig(out=out, robot=robot, seconds=seconds,
                                      render=not no_render))
        summary["lidar"] = _lidar_snapshots(out / "lidar", robot) if not no_render else {}
        if rollout_steps > 0:
            summary["rollout"] = _rollout(out / "rollout", rollout_steps, render=not no_render)
        (out / "summary.json").write_text(json.dumps(summary, indent=2))
        if pipeline:
            click.echo("pipeline (smoke scale):")
            summary["pipeline"] = _pipeline(out / "pipeline", video=not no_render)
            (out / "summary.json").write_text(json.dumps(summary, indent=2))
    except (PluginError, ConfigError, ValueError) as exc:
        raise _fail(exc) from exc
    click.echo(f"sparsetrav demo ({summary['stage']}), {summary['wall_time_s']:.0f} s")
    for name, run in summary["runs"].items():
        checks = ", ".join(f"{k}={'ok' if v else 'FAILED'}" for k, v in run["checks"].items())
        s = run["summary"]
        click.echo(f"  {name:18s} V_min {s['voltage_min_V']:.1f} V, hottest actuator "
                   f"I={s['thermal_max']:.2f}; {checks}")
        for kind, path in run["files"].items():
            click.echo(f"      {kind:5s} {path}")
    for label, path in summary["fabrication"].items():
        click.echo(f"  {label}: {path}")
    for name, snap in summary["lidar"].items():
        click.echo(f"  lidar {name}: {snap['valid_returns']} returns, "
                   f"{snap['returns_on_bars']} on bars -> {snap['files']['png']}")
    if "rollout" in summary:
        r = summary["rollout"]
        click.echo(f"  brachiate env ({r['num_envs']} envs, {r['steps']} steps): "
                   f"{r['env_steps_per_s']:.0f} env-steps/s -> {r.get('video', 'no video')}")
    if "pipeline" in summary:
        p = summary["pipeline"]
        click.echo(f"  pipeline: {p['report']} (teachers, students, exports, sim2sim tables)")
        click.echo(f"  {p['note']}")
    click.echo(f"outputs: {out.resolve()} (summary.json, plugins.json, PNG, MP4)")
    if not summary["all_checks_passed"]:
        raise SystemExit(1)


def _pipeline(out: pathlib.Path, video: bool) -> dict:
    from sparsetrav.cli.distill_cmd import export_student_of_run
    from sparsetrav.core.pipeline import BANNER, SmokePipelineConfig, run_smoke_pipeline

    run_smoke_pipeline(SmokePipelineConfig(out=out, video=video), export_student_of_run,
                       say=click.echo, progress=False)
    return {"report": str(out / "pipeline.md"), "json": str(out / "pipeline.json"),
            "note": BANNER}


def _lidar_snapshots(out: pathlib.Path, robot: str) -> dict:
    from sparsetrav.perception.lidar.snapshot import SnapshotConfig, take_snapshot

    shots = {}
    for scene, terrain, grid in (("standing", "ladder", "native"),
                                 ("standing", "ladder", "brachiation")):
        stats = take_snapshot(SnapshotConfig(out=out, robot=robot, scene=scene, terrain=terrain,
                                             grid=grid, model="training"))
        shots[f"{scene}_{terrain}_{grid}"] = stats
    return shots


def _rollout(out: pathlib.Path, steps: int, render: bool) -> dict:
    from sparsetrav.core.env.factory import make_env
    from sparsetrav.core.env.rollout import RolloutConfig, rollout

    env = make_env("brachiate", 16, ["task.terrain_variants=8"])
    video = out / "brachiate_env0" if render else None
    return rollout(env, RolloutConfig(steps=steps, actions="zero", video=video), out)


@click.command()
@click.option("--robot", default="pm01", show_default=True)
@click.option("--scene", default="standing", show_default=True,
              help="A built-in scene of the robot (pm01: standing, hanging).")
@click.option("--terrain", default=None, help="Add a registered terrain (e.g. ladder).")
@click.option("--seconds", type=float, default=5.0, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True, help="Terrain seed.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default="outputs/render",
              show_default=True)
@click.option("--width", type=int, default=640, show_default=True)
@click.option("--height", type=int, default=480, show_default=True)
@click.option("--model-extension", type=click.Path(dir_okay=False, path_type=pathlib.Path),
              default=None, help="A `sparsetrav sysid` fitted.yaml applied to the simulator.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="env.sim.<SimConfig key> (env.sim.nthread=1) or a HoldConfig field "
                   "(terrain_level=0.5). Repeatable.")
def render(robot: str, scene: str, terrain: str | None, seconds: float, seed: int,
           out: pathlib.Path, width: int, height: int,
           model_extension: pathlib.Path | None = None, overrides: tuple[str, ...] = ()) -> None:
    """Hold a robot in a scene under PD and render PNG + MP4 offscreen (MUJOCO_GL=egl)."""
    import numpy as np

    from sparsetrav.core.render import CameraConfig, ensure_offscreen_gl
    from sparsetrav.core.render.trace_video import render_qpos_trace
    from sparsetrav.core.scene_hold import HoldConfig, apply_hold_overrides, hold_scene

    ensure_offscreen_gl()
    try:
        cfg = HoldConfig(robot=robot, scene=scene, terrain=terrain, seconds=seconds, seed=seed,
                         model_extension=str(model_extension or ""))
        cfg = apply_hold_overrides(cfg, overrides)
        model, trace = hold_scene(cfg)
        camera = CameraConfig(width=width, height=height)
    except (PluginError, ConfigError, ValueError) as exc:
        raise _fail(exc) from exc
    stem = scene if terrain is None else f"{scene}_{terrain}"
    base = int(np.flatnonzero(model.jnt_type == 0)[0])
    files = render_qpos_trace(model, trace.time, trace.qpos, out, stem, camera,
                              track_body=int(model.jnt_bodyid[base]))
    (out / f"{stem}.json").write_text(json.dumps(trace.summary(), indent=2))
    for kind, path in files.items():
        click.echo(f"{kind}: {path}")
    click.echo(f"json: {out / f'{stem}.json'}")
