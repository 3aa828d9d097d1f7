"""One deploy session end to end (what ``sparsetrav deploy POLICY`` runs).

Load the exported student (ONNX through onnxruntime, or TorchScript), check
its metadata against the robot config *before* touching the robot, build the
transport registered under ``register_hardware``, start the recorder, wire
the operator (scheduled commands, stdin), run the loop, write
``summary.json``. Torch runs on one thread: the loop is latency-bound, and
extra threads only contend with the robot's own processes.
"""

from __future__ import annotations

import json
import pathlib
import sys
from collections.abc import Callable, Sequence
from typing import Any

import torch

from sparsetrav.core.plugins import Registry, get_registry
from sparsetrav.core.policy import PolicyMetadata, load_policy
from sparsetrav.hardware.pm01.deploy.operator import OperatorCommand, OperatorQueue, read_stdin
from sparsetrav.hardware.pm01.deploy.recorder import Recorder, RecorderConfig
from sparsetrav.hardware.pm01.deploy.robot_config import check_policy_fits_robot, deploy_robot
from sparsetrav.hardware.pm01.deploy.runtime import DeployRuntime, RuntimeConfig

SUMMARY_FILE = "summary.json"


def run_deploy(policy: str | pathlib.Path, out_dir: str | pathlib.Path, *,
               transport: str = "sim", transport_config: Any = None,
               runtime: RuntimeConfig | None = None, duration_s: float | None = None,
               policy_format: str | None = None, robot: str = "pm01",
               schedule: Sequence[tuple[float, OperatorCommand]] = (), stdin: bool = False,
               recorder: RecorderConfig | None = None, registry: Registry | None = None,
               on_flush: Callable[[dict[str, int]], None] | None = None) -> dict:
    """Run one session; returns the loop summary plus ``out_dir``, ``bag`` and ``events``."""
    registry = registry or get_registry()
    runtime = runtime or RuntimeConfig()
    if transport != "sim" and not runtime.realtime:
        raise ValueError(f"--no-realtime is for the in-process sim only; transport "
                         f"{transport!r} talks to a robot that runs in real time")
    path = pathlib.Path(policy)
    target = deploy_robot(robot, registry)
    # Refuse a mismatch before loading the network or connecting to anything.
    check_policy_fits_robot(PolicyMetadata.read(path if path.is_dir() else path.parent), target)
    loaded = load_policy(path, policy_format)
    spec = registry.get("hardware", transport)
    link = spec.build(transport_config)
    torch.set_num_threads(1)
    # The recorder thread shares the GIL; hand it back to the control thread within 1 ms
    # (Python's default switch interval is 5 ms, half a deadline).
    sys.setswitchinterval(0.001)
    out = pathlib.Path(out_dir)
    rec = Recorder(out, recorder, on_flush=on_flush)
    operator = OperatorQueue()
    for at, command in schedule:
        operator.put(command, at_s=at)
    if stdin:
        read_stdin(operator)
    loop = DeployRuntime(loaded, target, link, runtime, operator=operator, recorder=rec)
    try:
        loop.connect()
    except BaseException:
        link.close()
        rec.close()
        raise
    summary = loop.run(duration_s)
    summary.update({"policy": str(policy), "format": loaded.format, "transport": transport,
                    "out_dir": str(out), "bag": str(rec.bag_path),
                    "events": str(out / "events.jsonl"), "recorder_dropped": rec.dropped})
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=2) + "\n")
    return summary
