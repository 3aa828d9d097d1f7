"""Speed of the model-gap finder: a 60 s log at 50 Hz analysed in under 60 s on 2 cores.

The log is synthetic (hidden torque_bias + battery_sag + joint_friction, nuisances
on); the timed part is ``analyze_log`` + ``write_outputs`` (reading, the actuator,
battery and dynamics replays, stepwise search, bootstraps, report and plots), not
the synthesis. The log carries no lidar frames (the lidar channel's 60 s speed
is not measured yet, docs/sysid.md).
"""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.output import write_outputs
from sparsetrav.core.sysid.synth import SynthConfig, synthesize

pytestmark = pytest.mark.benchmark


def test_sysid_60s_log_under_60s(benchmark, tmp_path):
    torch.set_num_threads(2)
    truth = {"torque_bias": {"bias": 1.0}, "battery_sag": {"k_sag_scale": 1.5},
             "joint_friction": {"coulomb": 1.0, "viscous": 0.2}}
    log = synthesize(tmp_path / "log", truth, seed=5, cfg=SynthConfig(duration_s=60.0))

    def run():
        analysis = analyze_log(log)
        write_outputs(analysis, tmp_path / "out")
        return analysis

    analysis = benchmark.pedantic(run, rounds=1, iterations=1)
    assert "dynamics" in analysis.channels  # the dynamics channel was on
    assert sorted(e["name"] for e in analysis.summary["effects"]) == sorted(truth)
    friction = next(e for e in analysis.summary["effects"] if e["name"] == "joint_friction")
    assert abs(friction["params"]["coulomb"] - 1.0) < 0.15
    assert benchmark.stats.stats.max < 60.0
