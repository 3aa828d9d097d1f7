"""The GPU check (scripts/gpu_check.sh) rehearsed on warp's CPU device, so it cannot rot unrun.

The same shell script and module a GPU session runs, at CI size: 2 parity envs for
20 control steps, throughput at 2 and 4 envs, a 2-iteration burst at 4 envs resumed
from the committed brachiation checkpoint. Checked: every stage ends ``ok``, the
JSON has the figures the GPU session reports, a slimmed checkpoint newer than the
committed one comes back with its curve, ``OUT`` fits what the device tool returns
(at most 8 plain files under 16 MiB), and no stage imports a package the GPU
bundle leaves out. Marked ``warp`` (compiles mujoco_warp's CPU kernels when
``WARP_CACHE_PATH`` is cold) and ``slow``.
"""

from __future__ import annotations

import importlib.util
import json
import os
import pathlib
import re
import subprocess
import sys

import pytest
import torch

pytest.importorskip("mujoco_warp", reason="mujoco-warp is not installed "
                    "(pip install 'sparsetrav-core[warp]')")

pytestmark = [pytest.mark.warp, pytest.mark.slow]

ROOT = pathlib.Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "checkpoints" / "brachiate"
FILE_LIMIT = 16 << 20


def _not_needed_modules() -> tuple[str, ...]:
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        spec = importlib.util.spec_from_file_location("gpu_bundle", ROOT / "scripts/gpu_bundle.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "scripts"))
    return module.NOT_NEEDED_MODULES


def test_gpu_check_runs_end_to_end_on_the_warp_cpu_device(tmp_path):
    out, work = tmp_path / "out", tmp_path / "work"
    cmd = ["bash", str(ROOT / "scripts" / "gpu_check.sh"), "--minutes", "15", "--device", "cpu",
           "--sizes", "2,4", "--parity-steps", "20", "--probe-envs", "4",
           # 4 terrain variants: each is settled at build time, num_envs at a time
           # (32, the default, cost 16 x 50 control steps at 2 envs on warp's CPU device).
           "--task-set", "terrain_variants=4", "--task-set", "terrain_levels=1",
           "--step-seconds", "0.2", "--ppo-iterations", "1", "--burst-envs", "4",
           "--burst-max-iterations", "2", "--burst-min-s", "20", "--probe-s", "600",
           "--parity-s", "300", "--size-s", "200", "--work", str(work), str(out)]
    env = {**os.environ, "PYTHON": sys.executable}
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1500)
    log = (out / "gpu_check.log").read_text() if (out / "gpu_check.log").exists() else ""
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:] + log[-3000:]
    result = json.loads((out / "gpu_check.json").read_text())
    stages = result["stages"]
    for name in ("probe", "parity", "burst"):
        assert stages[name]["status"] == "ok", (name, stages[name].get("error"), log[-3000:])
    assert set(stages["throughput"]) == {"2", "4"}
    for n, rec in stages["throughput"].items():
        assert rec["status"] == "ok", (n, rec.get("error"))
        assert rec["step"]["env_steps_per_s"] > 0 and rec["ppo"]["env_steps_per_s"] > 0

    fig = result["figures"]
    assert fig["device"] == "cpu" and fig["cuda_graph"] is False
    assert fig["first_step_s"] > 0
    parity = stages["parity"]
    assert parity["steps_done"] == 20 and parity["window"] == 10
    assert parity["max_dqpos"] < parity["bound"] and parity["pass"] is True, parity
    assert set(fig["env_steps_per_s"]) == {"2", "4"}
    assert set(fig["targets"]) >= {"ppo_4096plus_at_least_100k", "parity_within_bound",
                                   "burst_env_steps_beat_3_cpu_hours"}
    assert fig["targets"]["ppo_4096plus_at_least_100k"] is None  # no 4096-env figure here
    assert fig["targets"]["cpu_3h_env_steps"] > 1e6  # the committed run's own rate x 3 h

    burst = stages["burst"]
    assert burst["start_iteration"] == 4350 and burst["num_envs"] == 4
    assert burst["iterations_run"] == 2 and burst["last_iteration"] == 4352
    assert burst["env_steps_added"] == 2 * 4 * 24
    assert burst["exact_resume"] is False  # committed checkpoints have no state file

    # What comes back: plain files at the top of OUT, within the device tool's limits.
    files = sorted(p for p in out.rglob("*") if p.is_file())
    assert len(files) <= 8, files
    for path in files:
        assert path.parent == out and re.fullmatch(r"[A-Za-z0-9._-]+", path.name)
        assert path.stat().st_size < FILE_LIMIT, path
    ckpt_path = out / burst["checkpoint"]
    assert ckpt_path.name == "model_4352.pt"
    ckpt = torch.load(ckpt_path, map_location="cpu", weights_only=False)
    assert ckpt["iter"] == 4352
    moments = [v for s in ckpt["optimizer_state_dict"]["state"].values()
               for k, v in s.items() if k != "step" and torch.is_tensor(v)]
    assert moments and all(m.dtype == torch.bfloat16 for m in moments)  # slimmed
    curve = (out / "curve.csv").read_text().splitlines()
    assert curve[-1].startswith("4352,") and len(curve) > 4000
    assert (out / "curve.png").stat().st_size > 0
    gpu_config = (out / "gpu_config.yaml").read_text()
    assert "sim.backend=warp" in gpu_config and "terrain_variants=4" in gpu_config
    assert (COMMITTED / "config.yaml").read_text().count("sim.backend") == 0  # untouched

    # Nothing the GPU bundle leaves out is imported by any stage.
    left_out = _not_needed_modules()
    records = [stages["probe"], stages["parity"], stages["burst"],
               *stages["throughput"].values()]
    for rec in records:
        assert not set(rec["modules"]) & set(left_out), (rec["stage"],
                                                         set(rec["modules"]) & set(left_out))
