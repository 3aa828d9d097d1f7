"""``sparsetrav sysid LOG``: the model-gap finder; ``sparsetrav sysid synth``: synthetic logs."""

from __future__ import annotations

import pathlib

import click

from sparsetrav.core.plugins import PluginError


class _SysidGroup(click.Group):
    """``sysid LOG ...`` runs the analysis; ``sysid synth ...`` the synthesizer."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            args = ["analyze", *args]
        return super().parse_args(ctx, args)


@click.group(cls=_SysidGroup)
def sysid() -> None:
    """Find what the simulation gets wrong in a robot log, name the cause, measure the gain.

    \b
    sparsetrav sysid LOG [--scene scene.xml] [--topic-map map.yaml] [--out DIR]
    sparsetrav sysid synth --effect NAME --param k=v --seed S --out LOG
    """


@sysid.command("analyze")
@click.argument("log", type=click.Path(path_type=pathlib.Path))
@click.option("--scene", type=click.Path(exists=True, dir_okay=False, path_type=pathlib.Path),
              default=None, help="Scene MJCF [default: the log's /sparsetrav/scene].")
@click.option("--topic-map", type=click.Path(path_type=pathlib.Path), default=None,
              help="YAML remapping of topics and joint names.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default=None,
              help="Output folder [default: runs/sysid/<log name>].")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of the bootstraps (null threshold, intervals).")
def analyze(log: pathlib.Path, scene: pathlib.Path | None, topic_map: pathlib.Path | None,
            out: pathlib.Path | None, seed: int) -> None:
    """Analyse LOG (a rosbag2/MCAP bag): summary.json, fitted.yaml, report.md/.html, plots."""
    from sparsetrav.core.logs import LogFormatError
    from sparsetrav.core.sysid.analyze import analyze_log
    from sparsetrav.core.sysid.output import write_outputs

    out = out or pathlib.Path("runs") / "sysid" / log.name
    try:
        analysis = analyze_log(log, topic_map=topic_map, seed=seed,
                               scene_xml=scene.read_text() if scene is not None else None)
        write_outputs(analysis, out)
    except (LogFormatError, PluginError, ValueError, FileNotFoundError) as exc:
        raise click.ClickException(str(exc)) from exc
    for eff in analysis.summary["effects"]:
        params = ", ".join(f"{k}={v:.4g}" for k, v in eff["params"].items())
        gains = ", ".join(f"{c} {100 * g:.0f}%" for c, g in eff["heldout_gain"].items())
        click.echo(f"effect {eff['name']}: {params} (held-out gain {gains})")
    if not analysis.summary["effects"]:
        click.echo("no effect: nothing in the library beats its null threshold")
    for name, c in analysis.summary["channels"].items():
        click.echo(f"{name}: RMSE {c['baseline_rmse']:.4g} -> {c['extended_rmse']:.4g} "
                   f"{analysis.channels[name].unit}")
    for u in analysis.summary["unexplained"]:
        click.echo(f"unexplained: {u['channel']} at {', '.join(u['where']['joints'][:6])}")
    click.echo(f"report: {out / 'report.md'}; model extension: {out / 'fitted.yaml'}")


def _params(values: tuple[str, ...]) -> dict[str, float]:
    out = {}
    for item in values:
        key, sep, value = item.partition("=")
        if not sep:
            raise click.BadParameter(f"{item!r}: use k=v, e.g. scale=1.1", param_hint="--param")
        try:
            out[key] = float(value)
        except ValueError:
            raise click.BadParameter(f"{item!r}: {value!r} is not a number",
                                     param_hint="--param") from None
    return out


@sysid.command("synth")
@click.option("--effect", "effects", multiple=True, metavar="NAME",
              help="Library effect to switch on (repeatable; none = a null log).")
@click.option("--param", "params", multiple=True, metavar="K=V",
              help="Parameter of the preceding --effect (repeatable; as given order).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--duration", type=float, default=20.0, show_default=True, help="Seconds.")
@click.option("--lidar/--no-lidar", default=False, show_default=True,
              help="Add 10 Hz lidar frames of a ladder scene (on whenever a lidar_* effect is).")
@click.option("--out", type=click.Path(path_type=pathlib.Path), required=True)
def synth(effects: tuple[str, ...], params: tuple[str, ...], seed: int, duration: float,
          lidar: bool, out: pathlib.Path) -> None:
    """Write a synthetic log (test stand, hidden effects, sensor nuisances) to OUT."""
    from sparsetrav.core.sysid.library import load_library
    from sparsetrav.core.sysid.synth import synth_config_with, synthesize

    library = load_library()
    chosen: dict[str, dict[str, float]] = {e: {} for e in effects}
    for key, value in _params(params).items():
        owners = [e for e in effects if key in library.get(e, None).param_names] if all(
            e in library for e in effects) else []
        if len(owners) != 1:
            raise click.BadParameter(f"{key!r} must be a parameter of exactly one --effect "
                                     f"({', '.join(effects) or 'none given'})",
                                     param_hint="--param")
        chosen[owners[0]][key] = value
    if out.exists():
        raise click.ClickException(f"{out} exists; synth writes a new bag")
    try:
        cfg = synth_config_with(duration_s=duration)
        if lidar or any(e in library and library[e].channel == "lidar" for e in chosen):
            from sparsetrav.perception.effects.synth import synthesize_with_lidar

            synthesize_with_lidar(out, chosen, seed=seed, cfg=cfg)
        else:
            synthesize(out, chosen, seed=seed, cfg=cfg)
    except (ValueError, PluginError) as exc:
        raise click.ClickException(str(exc)) from exc
    click.echo(f"synthetic log: {out} ({duration:g} s, effects: {chosen or 'none'})")
