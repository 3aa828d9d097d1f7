"""The project's own packages on a machine without pip's help: source folders plus dist-info.

Standard library only (the GPU machine runs it before anything is installed). An
editable install gives two things: the package sources on ``sys.path`` and a
``*.dist-info`` folder whose ``entry_points.txt`` the plugin registry reads
(``importlib.metadata.entry_points(group="sparsetrav")``). :func:`write` makes the
second from each ``pyproject.toml`` and returns the folders for ``PYTHONPATH``, so
the code that runs is always the working tree's (a fix made after the GPU bundle
was built still counts).
"""

from __future__ import annotations

import pathlib
import re
import shutil
import tomllib

# The distributions the GPU check needs (the test plugin under tests/ is not one).
PROJECT_DIRS = ("packages/*", "cli")


def pyprojects(root: pathlib.Path) -> list[pathlib.Path]:
    found = []
    for pattern in PROJECT_DIRS:
        found += sorted(p / "pyproject.toml" for p in root.glob(pattern)
                        if (p / "pyproject.toml").is_file())
    return found


def _dist_name(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name)


def _entry_points(project: dict) -> str:
    groups = dict(project.get("entry-points", {}))
    if project.get("scripts"):
        groups["console_scripts"] = project["scripts"]
    lines = []
    for group, entries in groups.items():
        lines.append(f"[{group}]")
        lines += [f"{name} = {target}" for name, target in entries.items()]
        lines.append("")
    return "\n".join(lines)


def write(root: pathlib.Path, target: pathlib.Path) -> list[str]:
    """Write one dist-info per project into ``target`` (replacing it); return
    ``[target, source folder, ...]`` in path order."""
    if target.exists():
        shutil.rmtree(target)
    target.mkdir(parents=True)
    paths = [str(target)]
    for pyproject in pyprojects(root):
        config = tomllib.loads(pyproject.read_text())
        project = config["project"]
        info = target / f"{_dist_name(project['name'])}-{project['version']}.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {project['name']}\n"
                                       f"Version: {project['version']}\n")
        (info / "entry_points.txt").write_text(_entry_points(project))
        find = config.get("tool", {}).get("setuptools", {}).get("packages", {}).get("find", {})
        for where in find.get("where", ["."]):
            paths.append(str((pyproject.parent / where).resolve()))
    return paths
