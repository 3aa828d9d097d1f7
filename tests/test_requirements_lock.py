"""The installed environment is the one requirements.lock pins.

``make demo``, ``make test`` and CI install requirements.lock; an installed version that
differs from it (a hand-installed upgrade, a stale venv, a lock edited without
reinstalling) fails here, naming the package. ``SPARSETRAV_LOCK_CHECK=0`` turns the
comparison with the installed versions off (``make test-latest`` runs on newer versions by
design); the lock's own consistency with the packages' ranges is checked always.
"""

from __future__ import annotations

import os
import pathlib
import re
from collections.abc import Mapping
from importlib.metadata import distributions, requires

import pytest
from packaging.requirements import Requirement
from packaging.version import Version

ROOT = pathlib.Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
OWN_PREFIX = "sparsetrav"  # the project's editable distributions are not in the lock
NOT_LOCKED = {"pip"}  # the installer itself (the Makefile upgrades it first)
FIX = "reinstall from the lock (`make clean && make test`) or re-resolve it (`make lock`)"


def normalize(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def parse_lock(text: str) -> dict[str, str]:
    """{normalized name: version} of a lock's ``name==version`` lines."""
    pins = {}
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, version = line.partition("==")
        if not sep or not version:
            raise ValueError(f"requirements.lock line {n}: {raw!r} is not name==version")
        pins[normalize(name)] = version.strip()
    return pins


def base_version(version: str) -> str:
    """The version without a local label (torch's ``2.13.0+cpu`` is ``2.13.0``)."""
    return Version(version).base_version if "+" in version else version


def drift(pins: Mapping[str, str], installed: Mapping[str, str]) -> list[str]:
    """One line per package whose installed version differs from its pin, is missing, or
    is installed without a pin."""
    lines = []
    for name, want in sorted(pins.items()):
        have = installed.get(name)
        if have is None:
            lines.append(f"{name}: pinned {want} in requirements.lock, not installed")
        elif base_version(have) != want:
            lines.append(f"{name}: installed {have}, requirements.lock pins {want}")
    for name in sorted(set(installed) - set(pins)):
        if not name.startswith(OWN_PREFIX) and name not in NOT_LOCKED:
            lines.append(f"{name}: installed {installed[name]}, not in requirements.lock")
    return lines


def installed_versions() -> dict[str, str]:
    return {normalize(d.metadata["Name"]): d.version for d in distributions()}


def own_requirements() -> list[tuple[str, Requirement]]:
    """(distribution, requirement) for every dependency the project's packages declare."""
    out = []
    for dist in distributions():
        name = normalize(dist.metadata["Name"])
        if name.startswith(OWN_PREFIX):
            for text in requires(dist.metadata["Name"]) or []:
                out.append((name, Requirement(text)))
    return out


def test_lock_parses_and_pins_torch_cpu():
    pins = parse_lock(LOCK.read_text())
    assert len(pins) > 50, "the lock should pin transitive dependencies too"
    assert pins["torch"] == "2.13.0"
    assert pins["rsl-rl-lib"].startswith("5.")


def test_drift_names_the_changed_package():
    # A lock with one pin edited by hand: the check names exactly that package.
    pins = parse_lock(LOCK.read_text())
    installed = dict(pins)
    installed["torch"] = "2.13.0+cpu"  # a local label is not drift
    assert drift(pins, installed) == []
    edited = parse_lock(LOCK.read_text().replace(f"numpy=={pins['numpy']}", "numpy==1.26.0"))
    assert drift(edited, installed) == [
        f"numpy: installed {pins['numpy']}, requirements.lock pins 1.26.0"]
    missing = {k: v for k, v in installed.items() if k != "tqdm"}
    assert drift(pins, missing) == [f"tqdm: pinned {pins['tqdm']} in requirements.lock, "
                                    "not installed"]
    extra = {**installed, "left-pad": "1.0"}
    assert drift(pins, extra) == ["left-pad: installed 1.0, not in requirements.lock"]


def test_lock_satisfies_the_packages_ranges():
    """Every dependency a sparsetrav distribution declares is pinned within its range."""
    pins = parse_lock(LOCK.read_text())
    bad = []
    for dist, req in own_requirements():
        if req.marker is not None and not req.marker.evaluate({"extra": "warp"}):
            continue
        name = normalize(req.name)
        if name.startswith(OWN_PREFIX):
            continue
        if name not in pins:
            bad.append(f"{dist} needs {req}; requirements.lock has no {name}")
        elif not req.specifier.contains(pins[name], prereleases=True):
            bad.append(f"{dist} needs {req}; requirements.lock pins {name}=={pins[name]}")
    assert not bad, "\n".join(bad)


@pytest.mark.skipif(os.environ.get("SPARSETRAV_LOCK_CHECK") == "0",
                    reason="SPARSETRAV_LOCK_CHECK=0 (make test-latest)")
def test_installed_environment_matches_the_lock():
    lines = drift(parse_lock(LOCK.read_text()), installed_versions())
    assert not lines, "environment differs from requirements.lock; " + FIX + ":\n" + \
        "\n".join(lines)


def test_lock_script_diff_names_what_differs(tmp_path):
    # `make test-latest` prints this: the installed versions that differ from a lock.
    import importlib.util

    spec = importlib.util.spec_from_file_location("lock_requirements",
                                                  ROOT / "scripts" / "lock_requirements.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    lock = tmp_path / "requirements.lock"
    pins = parse_lock(LOCK.read_text())
    lock.write_text(f"# header\npytest=={pins['pytest']}\nnumpy==1.0.0\nno-such-dist==1.0\n")
    have = installed_versions()
    assert mod.installed_vs_lock(lock) == ["no-such-dist: 1.0 -> not installed",
                                           f"numpy: 1.0.0 -> {have['numpy']}"]
