"""``sparsetrav scoreboard FILE...``: regenerate (or check) the levels tables in Markdown files."""

from __future__ import annotations

import pathlib

import click


@click.command()
@click.argument("files", nargs=-1, required=True,
                type=click.Path(exists=True, dir_okay=False, path_type=pathlib.Path))
@click.option("--from", "root", type=click.Path(exists=True, file_okay=False,
                                                path_type=pathlib.Path),
              default="checkpoints", show_default=True,
              help="Folder whose */levels.json files the tables are built from.")
@click.option("--check", is_flag=True,
              help="Write nothing; exit 1 if any file's tables differ from the JSON (CI).")
def scoreboard(files: tuple[pathlib.Path, ...], root: pathlib.Path, check: bool) -> None:
    """Regenerate the `<!-- levels:begin -->` … `<!-- levels:end -->` (and `levels-detail`)
    blocks of FILES from the `levels.json` files of `sparsetrav evaluate RUN --suite levels`.
    """
    from sparsetrav.core.evaluate.scoreboard import load_results, update_file

    try:
        results = load_results(root)
        stale = [f for f in files if update_file(f, results, write=not check)]
    except (FileNotFoundError, ValueError) as exc:
        raise click.ClickException(str(exc)) from exc
    for f in files:
        state = ("stale" if check else "updated") if f in stale else "up to date"
        click.echo(f"{f}: {state}")
    if check and stale:
        raise SystemExit(1)
