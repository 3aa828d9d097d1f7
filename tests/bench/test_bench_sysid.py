"""Speed of the model-gap finder: a 60 s log at 50 Hz analysed in under 60 s on 2 cores.

Two synthetic logs (nuisances on): joint-state only (hidden torque_bias +
battery_sag + joint_friction), and one with 10 Hz lidar frames (600; hidden
torque_bias + lidar_range_bias, synthesized through the lidar effects'
``extra["synthesize"]`` hook, so core's finder sees the lidar channel as a user's log
would feed it). The timed part is ``analyze_log`` + ``write_outputs`` (reading, the
replays, stepwise search, bootstraps, report and plots), not the synthesis.
"""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.output import write_outputs
from sparsetrav.core.sysid.synth import SynthConfig, synthesize

pytestmark = pytest.mark.benchmark
LOG = SynthConfig(duration_s=60.0)


def _timed_analysis(benchmark, log, out):
    torch.set_num_threads(2)

    def run():
        analysis = analyze_log(log)
        write_outputs(analysis, out)
        return analysis

    analysis = benchmark.pedantic(run, rounds=1, iterations=1)
    assert benchmark.stats.stats.max < 60.0
    return analysis


def test_sysid_60s_log_under_60s(benchmark, tmp_path):
    truth = {"torque_bias": {"bias": 1.0}, "battery_sag": {"k_sag_scale": 1.5},
             "joint_friction": {"coulomb": 1.0, "viscous": 0.2}}
    log = synthesize(tmp_path / "log", truth, seed=5, cfg=LOG)
    analysis = _timed_analysis(benchmark, log, tmp_path / "out")
    assert "dynamics" in analysis.channels  # the dynamics channel was on
    assert sorted(e["name"] for e in analysis.summary["effects"]) == sorted(truth)
    friction = next(e for e in analysis.summary["effects"] if e["name"] == "joint_friction")
    assert abs(friction["params"]["coulomb"] - 1.0) < 0.15


def test_sysid_60s_log_with_lidar_under_60s(benchmark, tmp_path):
    lidar = [e for e in load_library().values() if "synthesize" in e.extra]
    if not lidar:
        pytest.skip("no lidar effects registered (install sparsetrav-perception)")
    truth = {"torque_bias": {"bias": 1.0}, "lidar_range_bias": {"bias": 0.02}}
    log = tmp_path / "log60"
    lidar[0].extra["synthesize"](log, truth, seed=5, cfg=LOG)
    analysis = _timed_analysis(benchmark, log, tmp_path / "out")
    assert {"dynamics", "lidar"} <= set(analysis.channels)
    assert sorted(e["name"] for e in analysis.summary["effects"]) == sorted(truth)
