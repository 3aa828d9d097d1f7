"""Logs the finder did not make: the independent generator (``indepgen``) hides each effect.

The generator shares no code with the finder's replay (its own drives, the
paper's battery equation, kinematic targets, a 16-ray cone lidar from the E1R
facts, the bag written with ``rosbags``); the finder, blind, must name what was
hidden (``indepgen.cases``). The default run keeps the battery channel searched
alone and the lidar channel's construction (a few seconds of data); the full
searches (``analyze_log``: 40-100 s a log at load 4, lidar logs 3-4 min) are
``benchmark``. Cases the library cannot express yet are strict xfails.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sparsetrav.core.logs import read_log
from sparsetrav.core.sysid.analyze import analyze_log, baseline_of, build_channels
from sparsetrav.core.sysid.channels import BatteryChannel
from sparsetrav.core.sysid.finder import find_effects
from sparsetrav.core.sysid.joint_effects import parent_name
from sparsetrav.core.sysid.library import load_library

sys.path.insert(0, str(Path(__file__).parent))
from indepgen.cases import CASES
from indepgen.drive import Battery

LIBRARY = load_library()
HAS_LIDAR = any(e.channel == "lidar" for e in LIBRARY.values())


def _within(effect: str, fitted: dict, intervals: dict, truth: dict) -> list[str]:
    """Parameters off the truth by more than max(3 interval widths, 15 % of its departure)."""
    bad = []
    for p in LIBRARY[parent_name(effect)].params:
        if p.name not in truth:
            continue
        lo, hi = intervals[p.name]
        tol = max(3 * (hi - lo), 0.15 * abs(truth[p.name] - p.neutral))
        if abs(fitted[p.name] - truth[p.name]) > tol + 1e-9:
            bad.append(f"{effect}.{p.name}: {fitted[p.name]:.4g} for {truth[p.name]:.4g}")
    return bad


def check_case(name: str, summary: dict) -> None:
    case = CASES[name]
    named = [e["name"] for e in summary["effects"]]
    if case.expect is None:
        wrong = [n for n in named if LIBRARY[parent_name(n)].channel in case.channels]
        assert not wrong, f"{name}: out-of-library truth misnamed {wrong}"
        flagged = {u["channel"] for u in summary["unexplained"]}
        assert set(case.channels) <= flagged, f"{name}: not flagged ({summary['unexplained']})"
        return
    assert set(named) == set(case.expect), f"{name}: named {named}, hidden {sorted(case.expect)}"
    if not case.expect:  # a clean log: no name and no flag
        assert summary.get("unexplained", []) == [], f"{name}: flagged {summary['unexplained']}"
    for eff in summary["effects"]:
        bad = _within(eff["name"], eff["params"], eff["intervals"], case.expect[eff["name"]])
        assert not bad, f"{name}: {bad}"


def test_generator_imports_no_finder_code():
    here = str(Path(__file__).parent)
    code = (f"import sys; sys.path.insert(0, {here!r}); import indepgen.generate, "
            "indepgen.cone_lidar, indepgen.bag; bad = sorted(m for m in sys.modules if "
            "m.startswith(('sparsetrav.core', 'sparsetrav.perception'))); print(bad); "
            "assert not bad")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_generator_battery_is_the_papers_equation():
    b = Battery(t_rec=0.2)
    b.step(100.0)
    target = 51.0 - 0.0375 * 100.0
    assert b.v == pytest.approx(51.0 + 0.005 / 0.2 * (target - 51.0))
    assert b.nu_prev == 1.0  # the envelope of the next step uses V_{t-1}
    for _ in range(2000):
        b.step(1000.0)  # far below the floor: the voltage settles on V_min
    assert b.v == pytest.approx(30.0, abs=1e-6)


def _battery_search(path):
    from sparsetrav.core.plugins import get_registry

    log = read_log(path)
    robot, base, joints = baseline_of(log, get_registry())
    log = read_log(path, expected_joints=robot.joint_names)
    channel = BatteryChannel(log, base, joints, LIBRARY)
    return find_effects({"battery": channel}, LIBRARY)


@pytest.mark.parametrize("name", ["battery_t_rec", "battery_v_min"])
def test_battery_constant_named_on_the_battery_channel(indep_log, name):
    """T_rec and V_min, which a k_sag scale cannot stand for (issue 22)."""
    result = _battery_search(indep_log(CASES[name].hidden, seed=3, duration=8.5))
    summary = {"effects": [{"name": a.effect.name, "params": a.values,
                            "intervals": a.intervals} for a in result.accepted]}
    check_case(name, summary)


@pytest.mark.skipif(not HAS_LIDAR, reason="no lidar effects registered (perception)")
def test_lidar_baseline_without_artifacts_keeps_its_gate_and_floors(indep_log):
    """A declared lidar baseline with no edge / outlier / freeze artifacts and the
    sensor's own range window: the gate is the declared one and no noise floor collapses
    (the null frames' residuals stay within a few floors)."""
    path = indep_log({}, seed=5, duration=8.5, lidar=True)
    log = read_log(path)
    build = next(e.extra["channel"] for e in LIBRARY.values() if "channel" in e.extra)
    channel, note = build(log, LIBRARY)
    assert channel is not None, note
    assert tuple(channel.gate) == (0.1, 30.0)
    base = channel.residuals([{}])[0]
    worst = max(float(np.sqrt(np.mean(base[channel.joint == k] ** 2)))
                for k in np.unique(channel.joint))
    assert worst < 5.0, f"a baseline residual of {worst:.3g} noise floors on a null log"


def _ids(supported_only: bool):
    out = []
    for name, case in CASES.items():
        marks = [pytest.mark.benchmark]
        if not case.supported:
            marks.append(pytest.mark.xfail(strict=True, reason=case.note))
        if case.lidar and not HAS_LIDAR:
            marks.append(pytest.mark.skip(reason="no lidar effects registered"))
        out.append(pytest.param(name, marks=marks, id=name))
    return out


@pytest.mark.parametrize("name", _ids(False))
def test_independent_log_named(indep_log, name):
    """Through ``analyze_log`` (every channel the log feeds), 10 s of data (8.5 s with lidar)."""
    case = CASES[name]
    duration = 8.5 if case.lidar else 10.0
    analysis = analyze_log(indep_log(case.hidden, seed=1, duration=duration, lidar=case.lidar))
    print(name, [(e["name"], e["params"]) for e in analysis.summary["effects"]],
          [(u["channel"], u["where"]["joints"]) for u in analysis.summary["unexplained"]])
    check_case(name, analysis.summary)


@pytest.mark.skipif(not HAS_LIDAR, reason="no lidar effects registered (perception)")
def test_lidar_only_log_is_read_and_replayed(indep_log):
    """No /joint_states, /joint_commands or /battery: the lidar channel alone."""
    path = indep_log({}, seed=6, duration=8.5, lidar=True, proprio=False)
    from sparsetrav.core.plugins import get_registry

    log = read_log(path)
    assert log.t.size == 0 and log.lidar_t.size == 85
    robot, base, joints = baseline_of(log, get_registry())
    log = read_log(path, expected_joints=robot.joint_names)
    channels, notes = build_channels(log, robot, base, joints, LIBRARY)
    assert set(channels) == {"lidar"}, notes
    assert any("no joint states" in n for n in notes)
