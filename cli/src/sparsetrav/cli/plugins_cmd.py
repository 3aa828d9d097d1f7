"""``sparsetrav plugins``: what loaded, from which distribution, where each kind is chosen,
and what failed."""

from __future__ import annotations

import dataclasses
import json

import click

from sparsetrav.core.plugins import get_registry
from sparsetrav.core.plugins.report import (
    KIND_USES,
    format_table,
    plugin_rows,
    problem_lines,
    use_lines,
)


@click.command()
@click.option("--kind", default=None, help="Only this kind (robot, sensor, task, ...).")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@click.option("-v", "--verbose", is_flag=True, help="Show the full traceback of each load error.")
@click.option("--strict", is_flag=True, help="Exit 1 if any plugin failed to load or conflicts.")
def plugins(kind: str | None, as_json: bool, verbose: bool, strict: bool) -> None:
    """List registered plugins: kind, name, providing distribution and version, where each
    kind is chosen, load errors."""
    registry = get_registry()
    rows = [r for r in plugin_rows(registry) if kind is None or r.kind == kind]
    problems = problem_lines(registry)
    if as_json:
        click.echo(json.dumps({
            "plugins": [dataclasses.asdict(r) for r in rows],
            "uses": {k: KIND_USES.get(k, "") for k in dict.fromkeys(r.kind for r in rows)},
            "errors": [
                {"plugin": e.provider.plugin, "distribution": e.provider.distribution,
                 "version": e.provider.version, "stage": e.stage, "error": e.error}
                for e in registry.errors
            ],
            "conflicts": [
                {"kind": k, "name": n, "distributions": [r.provider.distribution for r in regs]}
                for (k, n), regs in registry.conflicts.items()
            ],
        }, indent=2))
    else:
        table = [[r.kind, r.name, r.distribution, r.version, r.status, r.summary] for r in rows]
        click.echo(format_table(table, ["kind", "name", "distribution", "version", "status",
                                        "summary"]))
        click.echo("\nwhere each kind is chosen:")
        for line in use_lines([r.kind for r in rows]):
            click.echo(f"  {line}")
        if problems:
            click.echo(f"\n{len(problems)} problem(s):", err=True)
            for line in problems:
                click.echo(f"  - {line}", err=True)
            if verbose:
                for e in registry.errors:
                    if e.details:
                        click.echo(f"\n--- {e.provider} ({e.stage}) ---\n{e.details}", err=True)
    if strict and problems:
        raise SystemExit(1)
