"""Speed of the model-gap finder: a 60 s log at 50 Hz analysed in under 60 s on 2 cores.

The log is synthetic (hidden torque_bias + battery_sag, nuisances on); the timed
part is ``analyze_log`` + ``write_outputs`` (reading, replay, stepwise search,
bootstraps, report and plots), not the synthesis. The log carries no lidar
frames: this version has no lidar replay (docs/sysid.md).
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
    log = synthesize(tmp_path / "log", {"torque_bias": {"bias": 1.0},
                                        "battery_sag": {"k_sag_scale": 1.5}},
                     seed=5, cfg=SynthConfig(duration_s=60.0))

    def run():
        analysis = analyze_log(log)
        write_outputs(analysis, tmp_path / "out")
        return analysis

    analysis = benchmark.pedantic(run, rounds=1, iterations=1)
    assert sorted(e["name"] for e in analysis.summary["effects"]) == ["battery_sag",
                                                                       "torque_bias"]
    assert benchmark.stats.stats.max < 60.0
