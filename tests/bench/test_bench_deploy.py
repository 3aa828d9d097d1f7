"""Deploy speed: the student's batch-1 forward in onnxruntime (one thread), and the whole
control loop over 60 s against `sparsetrav deploy sim-robot` on loopback.

Targets (issue "Deploy to the PM-01"): loop p99 < 5 ms including the forward; forward
alone p99 < 2 ms. Both are latencies, so the student forward is its own reference record
and the loop is reported as a ratio to it; p50/p99/max go to ``extra_info`` and
docs/deploy.md. The loop runs the production supervisor defaults (10 ms deadline) except
the joint-limit check, relaxed because the untrained student falls, and the two 0.1 s
timeouts (robot watchdog, lost communication), 0.5 s here so that one preemption of a
shared machine does not end the measurement (stalls still show in max and in missed).
Times are of the ticks that ran the student.
``SPARSETRAV_BENCH_DEPLOY_S`` shortens the 60 s run.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
import torch

from sparsetrav.core.bench import record_reference, record_throughput
from sparsetrav.core.policy import load_policy

FORWARD = "test_deploy_student_forward_batch1"
SECONDS = float(os.environ.get("SPARSETRAV_BENCH_DEPLOY_S", "60"))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from sparsetrav.perception.export import export_untrained_student

    return export_untrained_student(tmp_path_factory.mktemp("student"), torchscript=False)


def _percentiles(seconds: np.ndarray) -> dict:
    ms = np.asarray(seconds) * 1e3
    return {"p50_ms": float(np.percentile(ms, 50)), "p99_ms": float(np.percentile(ms, 99)),
            "max_ms": float(ms.max())}


@pytest.mark.benchmark(group="deploy")
def test_deploy_student_forward_batch1(benchmark, exported):
    torch.set_num_threads(1)
    policy = load_policy(exported, "onnx")  # onnxruntime, intra-op threads 1
    meta = policy.metadata
    a, e = meta.lidar["grid_shape"]
    obs = np.random.default_rng(0).normal(size=(1, meta.obs_dim)).astype(np.float32)
    lidar = np.full((1, a, e, 4), -1.0, dtype=np.float32)
    h = np.zeros((policy.num_layers, 1, policy.hidden_size), dtype=np.float32)
    times = []

    def step():
        t = time.perf_counter()
        policy.step_state(obs, lidar, h)
        times.append(time.perf_counter() - t)

    benchmark.pedantic(step, rounds=2000, iterations=1, warmup_rounds=100)
    stats = _percentiles(np.asarray(times[100:]))
    record_reference(benchmark, 1, "steps/s", threads=1, **stats)
    print(f"\nstudent forward (onnxruntime, batch 1, one thread): p50 {stats['p50_ms']:.3f} "
          f"ms, p99 {stats['p99_ms']:.3f} ms, max {stats['max_ms']:.1f} ms")
    # Gross regressions only, on the median: p99 on a shared machine measures its load.
    assert stats["p50_ms"] < 2.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.benchmark(group="deploy")
def test_deploy_control_loop_against_sim_robot(benchmark, exported, tmp_path):
    from sparsetrav.hardware.pm01.deploy.runtime import RuntimeConfig
    from sparsetrav.hardware.pm01.deploy.session import run_deploy
    from sparsetrav.hardware.pm01.deploy.supervisor import SupervisorConfig
    from sparsetrav.hardware.pm01.deploy.udp import UdpConfig

    port = _free_port()
    server = subprocess.Popen([sys.executable, "-m", "sparsetrav.cli.main", "deploy",
                               "sim-robot", "--port", str(port), "--scene", "hanging",
                               "--set", "command_timeout_s=0.5"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        while "udp://" not in server.stderr.readline():
            assert server.poll() is None, "sim-robot exited"
        runtime = RuntimeConfig(autostart=True,
                                supervisor=SupervisorConfig(joint_limit_margin=-3.0,
                                                            comm_timeout_s=0.5))
        result = {}

        def run():
            result.update(run_deploy(exported, tmp_path / "log", transport="udp",
                                     transport_config=UdpConfig(port=port), runtime=runtime,
                                     duration_s=SECONDS))

        benchmark.pedantic(run, rounds=1, iterations=1)
        server.wait(timeout=30)
    finally:
        if server.poll() is None:
            server.kill()
    loop = result["policy_loop_ms"]
    record_throughput(benchmark, result["ticks"], "ticks/s", FORWARD, seconds=SECONDS,
                      policy_ticks=result["policy_ticks"],
                      p50_ms=loop["p50"], p99_ms=loop["p99"], max_ms=loop["max"],
                      missed_deadlines=result["missed_deadlines"], ticks=result["ticks"],
                      trips=result["trips"], link=result["transport_stats"])
    print(f"\ndeploy loop over {SECONDS:.0f} s: p50 {loop['p50']:.2f} ms, p99 "
          f"{loop['p99']:.2f} ms, max {loop['max']:.1f} ms over {result['policy_ticks']} "
          f"policy ticks, missed "
          f"{result['missed_deadlines']}/{result['ticks']}, trips {result['trips']}")
    assert result["ticks"] == round(SECONDS * 50)
