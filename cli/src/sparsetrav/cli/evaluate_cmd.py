"""``sparsetrav evaluate POLICY --suite sim2sim``: the paper's sim-to-sim tables for a policy;
``--suite levels``: a teacher run's success at fixed curriculum levels."""

from __future__ import annotations

import pathlib

import click

from sparsetrav.core.config import ConfigError
from sparsetrav.core.plugins import PluginError

SUITES = ("sim2sim", "levels")


@click.command()
@click.argument("policy")
@click.option("--suite", type=click.Choice(SUITES), default="sim2sim", show_default=True)
@click.option("--trials", type=int, default=10, show_default=True,
              help="Trials (envs) per configuration.")
@click.option("--out", type=click.Path(path_type=pathlib.Path), default=None,
              help="Output folder [default: runs/eval/<policy name>].")
@click.option("--video/--no-video", default=False, show_default=True,
              help="Render one trial per configuration as MP4 (needs offscreen GL).")
@click.option("--part", "parts", multiple=True, metavar="PART",
              help="Parts (tables) to run, repeatable: those the task plugins declare, e.g. "
                   "traverse, ducking [default: the exported policy's task's; every part for "
                   "the zero/random baselines].")
@click.option("--format", "fmt", type=click.Choice(("onnx", "torchscript")), default=None,
              help="Which exported file to run [default: ONNX].")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="env.<EnvConfig key> (env.sim.nthread=1), task.<task config key>, "
                   "<part>.<part settings key> (traverse.heights=[1.7,1.8]) or a "
                   "Sim2SimConfig field (profile.cone=pyramidal). Repeatable.")
@click.option("--levels", "levels", default="0,0.25,0.5,0.75,1", show_default=True,
              help="--suite levels: curriculum levels to freeze, comma-separated.")
@click.option("--episodes", type=int, default=128, show_default=True,
              help="--suite levels: episodes (envs, one episode each) per level.")
@click.option("--validation/--no-validation", default=True, show_default=True,
              help="--suite levels: also run level 1 under the validation profile.")
@click.option("--seed", type=int, default=0, show_default=True, help="--suite levels: env seed.")
@click.option("--model-extension", type=click.Path(dir_okay=False, path_type=pathlib.Path),
              default=None, help="A `sparsetrav sysid` fitted.yaml applied to the simulator.")
def evaluate(policy: str, suite: str, trials: int, out: pathlib.Path | None, video: bool,
             parts: tuple[str, ...], fmt: str | None, overrides: tuple[str, ...],
             model_extension: pathlib.Path | None = None, levels: str = "0,0.25,0.5,0.75,1",
             episodes: int = 128, validation: bool = True, seed: int = 0) -> None:
    """Evaluate POLICY (an exported policy folder, or the baselines `zero` / `random`).

    Writes sim2sim.json, sim2sim.md (the paper's table), PNG plots and, with
    --video, one MP4 per configuration. With --suite levels, POLICY is a `sparsetrav
    train` run folder (e.g. checkpoints/jump_up); --set takes task./env. overrides and
    levels.json, levels.md and levels.png go to --out [default: the run folder].
    """
    from sparsetrav.core.evaluate import Sim2SimConfig, resolve_policy, run_sim2sim
    from sparsetrav.core.evaluate.suite import apply_sim2sim_overrides
    from sparsetrav.core.policy import MetadataError

    if suite == "levels":
        from sparsetrav.cli.levels_cmd import evaluate_levels

        try:
            results = evaluate_levels(policy, levels, episodes, validation, seed, out,
                                      overrides)
        except (PluginError, ConfigError, MetadataError, ValueError, FileNotFoundError,
                RuntimeError) as exc:
            raise click.ClickException(str(exc)) from exc
        for key, path in results["files"].items():
            click.echo(f"{key}: {path}")
        return
    try:
        factory, default_parts, name = resolve_policy(policy, fmt)
        cfg = Sim2SimConfig(trials=trials, video=video,
                            parts=tuple(parts) or default_parts or ())
        cfg = apply_sim2sim_overrides(cfg, overrides)
        if model_extension is not None:
            import dataclasses

            from sparsetrav.core.sysid.extension import load_extension

            load_extension(model_extension)  # fail before any env is built, naming the problem
            cfg = dataclasses.replace(cfg, profile=dataclasses.replace(
                cfg.profile, model_extension=str(model_extension)))
        out = out or pathlib.Path("runs") / "eval" / pathlib.Path(policy).name
        results = run_sim2sim(factory, cfg, out, name, progress=click.echo)
    except (PluginError, ConfigError, MetadataError, ValueError, FileNotFoundError,
            TypeError) as exc:
        raise click.ClickException(str(exc)) from exc
    for key, path in results["files"].items():
        click.echo(f"{key}: {path}")
