"""Outputs of the sim2sim suite: results JSON, a Markdown report, the parts' plots.

Files in the output folder:

* ``sim2sim.json``: everything (config, each part's settings, per-configuration rates,
  counts, per-trial flags);
* ``sim2sim.md``: the validation profile, then each part's section (its
  :meth:`~sparsetrav.core.evaluate.parts.SuitePart.markdown`, e.g. the paper's table);
* each part's plots (:meth:`~sparsetrav.core.evaluate.parts.SuitePart.plot`).
"""

from __future__ import annotations

import json
import pathlib
from collections.abc import Sequence

NOT_APPLICABLE = "n/a"


def percent(value) -> str:
    """A success rate [%] as a table cell ("–" when there is none)."""
    return "–" if value is None else f"{value:.0f}"


def markdown(results: dict, parts: Sequence) -> str:
    """``sim2sim.md``: the profile line, then the section of every part with rows."""
    cfg = results["config"]
    prof = cfg["profile"]
    lines = [f"# Sim-to-sim evaluation: {results['policy']}", "",
             f"Validation profile: dt {prof['dt']} s × {prof['substeps']} substeps, "
             f"{prof['integrator']}, {prof['cone']} cone, {prof['iterations']} iterations, "
             f"contact timeconst {prof['contact_timeconst']} s, lidar "
             f"{prof['lidar_sensor'] if cfg['lidar'] else 'off'}, held-out randomization "
             f"{'on' if prof['randomization'] else 'off'}, disturbances "
             f"{'on' if prof['disturbances'] else 'off'}.", ""]
    for part in parts:
        if results.get(part.name):
            lines += [part.markdown(results[part.name]), ""]
    return "\n".join(lines)


def write_report(results: dict, out: pathlib.Path, parts: Sequence) -> dict[str, str]:
    """Write the files (module docstring); returns ``{key: path}``."""
    files: dict[str, pathlib.Path] = {"json": out / "sim2sim.json",
                                      "markdown": out / "sim2sim.md"}
    for part in parts:
        if results.get(part.name):
            files.update(part.plot(results[part.name], out))
    files["markdown"].write_text(markdown(results, parts))
    names = {k: str(v) for k, v in files.items()}
    files["json"].write_text(json.dumps({**results, "files": names}, indent=2) + "\n")
    return names
