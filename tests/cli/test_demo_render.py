"""`sparsetrav demo` and `sparsetrav render` as a user runs them (small and short)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

SPARSETRAV = pathlib.Path(sys.executable).with_name("sparsetrav")


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([str(SPARSETRAV), *args], capture_output=True, text=True, env=env,
                          timeout=300)


def test_demo_writes_its_summary_and_says_where(tmp_path):
    proc = _run("demo", "--out", str(tmp_path), "--seconds", "1.0", "--no-render",
                "--rollout-steps", "5", "--no-pipeline")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert str(tmp_path.resolve()) in proc.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["all_checks_passed"]
    assert set(summary["runs"]) == {"standing", "hanging", "standing_ladder"}
    hang = summary["runs"]["hanging"]
    assert hang["checks"] == {"both_hooks_held_throughout": True, "feet_off_the_ground": True}
    assert 30.0 <= hang["summary"]["voltage_min_V"] < 51.0
    assert pathlib.Path(summary["fabrication"]["hook_plate_dxf"]).exists()
    assert summary["rollout"]["task"] == "brachiate" and summary["rollout"]["steps"] == 5
    plugins = json.loads((tmp_path / "plugins.json").read_text())
    assert {"kind": "robot", "name": "pm01"}.items() <= plugins["plugins"][
        [p["name"] for p in plugins["plugins"]].index("pm01")].items()


def test_render_writes_png_mp4_and_json(tmp_path):
    proc = _run("render", "--scene", "hanging", "--seconds", "0.3", "--width", "96",
                "--height", "64", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    png, mp4 = tmp_path / "hanging.png", tmp_path / "hanging.mp4"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert mp4.stat().st_size > 1000 and b"ftyp" in mp4.read_bytes()[:64]
    assert json.loads((tmp_path / "hanging.json").read_text())["seconds"] > 0.25


def test_render_unknown_scene_is_a_clear_error(tmp_path):
    proc = _run("render", "--scene", "hangin", "--out", str(tmp_path))
    assert proc.returncode != 0
    assert "hanging" in proc.stderr and "Traceback" not in proc.stderr
