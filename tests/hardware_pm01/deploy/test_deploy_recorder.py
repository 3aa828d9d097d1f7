"""The recorder: a deploy killed with SIGKILL leaves a bag that reads back up to its last
flush; a finished deploy (through the CLI) leaves a closed bag with every topic."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
from click.testing import CliRunner

from sparsetrav.core.logs import read_log

CHILD = textwrap.dedent("""
    import json, sys
    from sparsetrav.hardware.pm01.deploy.recorder import RecorderConfig
    from sparsetrav.hardware.pm01.deploy.runtime import RuntimeConfig
    from sparsetrav.hardware.pm01.deploy.session import run_deploy
    from sparsetrav.hardware.pm01.deploy.sim_robot import SimRobotConfig

    def flushed(counts):
        print(json.dumps(counts), flush=True)

    run_deploy(sys.argv[1], sys.argv[2], transport="sim",
               transport_config=SimRobotConfig(scene="standing"),
               runtime=RuntimeConfig(autostart=True), duration_s=60.0,
               recorder=RecorderConfig(flush_interval_s=0.2), on_flush=flushed)
""")


def test_sigkill_leaves_every_message_before_the_last_flush(exported, tmp_path):
    out = tmp_path / "run"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(exported), str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    last: dict = {}
    flushes = 0
    deadline = time.monotonic() + 90
    try:
        while time.monotonic() < deadline:
            line = child.stdout.readline()
            if not line:
                break
            counts = json.loads(line)
            flushes += counts.get("/joint_states", 0) > 0
            last = counts
            if flushes >= 4:  # a few flushed chunks, the run still going
                break
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=10)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == -signal.SIGKILL and flushes >= 4, (child.returncode, last)

    log = read_log(out / "bag")
    assert log.truncated  # never closed: read by scanning its chunks
    for topic, n in last.items():
        assert log.counts.get(topic, 0) >= n, (topic, log.counts.get(topic), n)
    # Nothing missing before the flush: one state per 20 ms tick (lock-step sim stamps).
    steps = np.round(np.diff(log.t) / 0.02)
    assert np.all(steps == 1), np.unique(steps)
    for t in (log.t, log.cmd_t, log.lidar_t, log.battery_t, log.imu_t):
        assert np.all(np.diff(t) > 0)
    assert log.config["kp"][0] == 110.0 and log.scene_xml.startswith("<mujoco")


def test_cli_sim_deploy_writes_a_closed_bag_with_every_topic(exported, tmp_path):
    from sparsetrav.cli.deploy_cmd import deploy

    out = tmp_path / "cli"
    result = CliRunner().invoke(deploy, [str(exported), "--transport", "sim", "--scene",
                                         "standing", "--no-realtime", "--duration", "1",
                                         "--at", "0=start", "--at", "0.5=goal 1.5 0.2",
                                         "--at", "0.8=stop", "--no-stdin", "--out", str(out),
                                         "--format", "torchscript",
                                         # the untrained student falls: keep it running
                                         "--set", "supervisor.joint_limit_margin=-3.0"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ticks"] == 50 and summary["format"] == "torchscript"
    assert any(t.startswith("operator_stop") for t in summary["trips"]), summary["trips"]
    log = read_log(out / "bag")
    assert not log.truncated
    assert len(log.t) == 50 and len(log.cmd_t) == 50 and log.q.shape == (50, 24)
    assert len(log.lidar_t) == 10 and log.pose_pos.shape == (10, 3)
    assert np.isfinite(log.voltage).all() and len(log.imu_t) == 50
    assert sorted(log.config["action_scale"]) == [0.25] * 21 + [1.0] * 2  # forearm rolls 1.0
    assert log.config["model_version"]
    events = [json.loads(x) for x in (out / "events.jsonl").read_text().splitlines()]
    assert [e["fault"] for e in events][-1] == "operator_stop"


def test_connect_warms_the_policy_up_without_touching_its_state(make_runtime):
    runtime = make_runtime("torchscript")  # connected: warmed up once already
    calls = []
    step = runtime.policy.step_state

    def counting(obs, lidar, h):
        calls.append(obs.shape)
        return step(obs, lidar, h)

    runtime.policy.step_state = counting
    h = runtime.policy.h.copy()
    runtime.warm_up()
    # The warm-up input has the width of a real observation, and the GRU state is the same.
    assert calls == [(1, runtime.builder.width)] * 3
    assert np.array_equal(runtime.policy.h, h)
