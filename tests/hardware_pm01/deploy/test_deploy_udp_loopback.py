"""`sparsetrav deploy sim-robot` + `deploy --transport udp` on loopback, at real time.

Budget of the default run (a shared 2-core machine that also trains: load average 4-5
measured, so both processes get preempted for tens of ms): no supervisor trip, and at
most 5 % of the ticks over a 20 ms (one period) state-to-command deadline; the robot's
watchdog and the loop's communication timeout are 0.3 s instead of 0.1 s for the same
reason. The production defaults (10 ms, 0.1 s) are measured by the benchmark
(tests/bench/test_bench_deploy.py, docs/deploy.md). The untrained student may push a
joint past its stop; the joint-limit check is relaxed because this test is about the
link and the timing, not the policy.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time

import pytest

from sparsetrav.core.logs import read_log
from sparsetrav.hardware.pm01.deploy.operator import OperatorCommand
from sparsetrav.hardware.pm01.deploy.runtime import RuntimeConfig
from sparsetrav.hardware.pm01.deploy.session import run_deploy
from sparsetrav.hardware.pm01.deploy.supervisor import SupervisorConfig
from sparsetrav.hardware.pm01.deploy.udp import UdpConfig

MISS_BUDGET = 0.05
DEADLINE_S = 0.02
TIMEOUT_S = 0.3


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serve(port: int) -> subprocess.Popen:
    proc = subprocess.Popen(
        [sys.executable, "-m", "sparsetrav.cli.main", "deploy", "sim-robot", "--port",
         str(port), "--scene", "hanging", "--set", f"command_timeout_s={TIMEOUT_S}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # the server prints one line once it listens
        line = proc.stderr.readline()
        if "udp://" in line:
            return proc
        if proc.poll() is not None:
            raise RuntimeError(f"sim-robot exited: {proc.stderr.read()}")
    proc.kill()
    raise TimeoutError("sim-robot did not come up within 60 s")


def run_loopback(exported, tmp_path, seconds: float) -> tuple[dict, dict]:
    port = _free_port()
    server = _serve(port)
    try:
        runtime = RuntimeConfig(autostart=True,
                                supervisor=SupervisorConfig(
                                    joint_limit_margin=-0.5, deadline_s=DEADLINE_S,
                                    comm_timeout_s=TIMEOUT_S))
        summary = run_deploy(exported, tmp_path / "log", transport="udp",
                             transport_config=UdpConfig(port=port), runtime=runtime,
                             duration_s=seconds,
                             schedule=[(1.0, OperatorCommand("goal", (1.0, 0.0)))])
        out, _ = server.communicate(timeout=30)  # it stops on the deploy's BYE
    finally:
        if server.poll() is None:
            server.kill()
    return summary, json.loads(out.strip().splitlines()[-1])


def _check(summary: dict, served: dict, seconds: float, tmp_path) -> None:
    ticks = round(seconds * 50)
    assert summary["ticks"] == ticks
    assert summary["running"] and summary["trips"] == [], summary["trips"]
    assert summary["missed_deadlines"] <= MISS_BUDGET * ticks, summary["loop_ms"]
    link = summary["transport_stats"]
    assert link["messages_lost"] == 0 and link["malformed"] == 0
    assert abs(link["lidar_frames"] - 10 * seconds) <= 3  # 10 Hz, asynchronous to the loop
    assert served["commands"] >= ticks and served["mode"] == "DAMPING"  # damped on BYE
    log = read_log(tmp_path / "log" / "bag")
    assert not log.truncated and len(log.t) >= 0.9 * ticks and len(log.cmd_t) >= ticks
    assert log.lidar_xyz.shape[1:] == (36, 48, 3) and len(log.lidar_t) >= 10 * seconds - 3
    assert log.scene_xml and "<mujoco" in log.scene_xml  # the sim sent its world


def test_sim_robot_and_udp_deploy_run_3s_within_the_deadline_budget(exported, tmp_path):
    summary, served = run_loopback(exported, tmp_path, 3.0)
    _check(summary, served, 3.0, tmp_path)


@pytest.mark.benchmark
def test_sim_robot_and_udp_deploy_run_10s_within_the_deadline_budget(exported, tmp_path):
    summary, served = run_loopback(exported, tmp_path, 10.0)
    _check(summary, served, 10.0, tmp_path)
