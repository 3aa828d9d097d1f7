"""``sparsetrav sysid``: outputs, summary schema, bad input named, nothing half-written."""

from __future__ import annotations

import json

import numpy as np
from click.testing import CliRunner

from sparsetrav.cli.main import cli
from sparsetrav.core.logs import LogWriter


def test_synth_then_analyze_writes_report_and_schema(tmp_path):
    runner = CliRunner()
    log = tmp_path / "log"
    res = runner.invoke(cli, ["sysid", "synth", "--effect", "torque_bias", "--param", "bias=1.5",
                              "--seed", "4", "--duration", "10", "--out", str(log)])
    assert res.exit_code == 0, res.output
    out = tmp_path / "out"
    res = runner.invoke(cli, ["sysid", str(log), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "effect torque_bias" in res.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"effects", "unexplained", "channels"}
    eff = summary["effects"][0]
    assert set(eff) == {"name", "effect", "joint", "params", "intervals", "heldout_gain"}
    assert eff["effect"] == "torque_bias" and eff["joint"] == "all"
    assert eff["name"] == "torque_bias" and abs(eff["params"]["bias"] - 1.5) < 0.1
    assert set(summary["channels"]["actuator"]) == {"baseline_rmse", "extended_rmse"}
    for name in ("report.md", "report.html", "fitted.yaml", "actuator.png", "battery.png"):
        assert (out / name).stat().st_size > 0
    assert "torque_bias" in (out / "fitted.yaml").read_text()


def _bad_bag(path, rate_hz=50.0, degrees=False, seconds=10.0):
    names = [f"J{i}" for i in range(24)]
    with LogWriter(path) as w:
        for i in range(int(seconds * rate_hz)):
            ns = 1 + int(i * 1e9 / rate_hz)
            q = np.full(24, 90.0 if degrees else 0.1)
            w.write_joint_state(ns, names, q, np.zeros(24), np.zeros(24))
            w.write_joint_command(ns, names, q)
    return path


def test_bad_input_is_named_and_out_untouched(tmp_path):
    runner = CliRunner()
    out = tmp_path / "out"
    res = runner.invoke(cli, ["sysid", str(_bad_bag(tmp_path / "bag")), "--out", str(out)])
    assert res.exit_code != 0
    assert "joint names do not match the robot" in res.output and "joints:" in res.output
    assert not out.exists()
    res = runner.invoke(cli, ["sysid", str(tmp_path / "nothing"), "--out", str(out)])
    assert res.exit_code != 0 and "no such file" in res.output and not out.exists()
    assert list(tmp_path.glob(".out.*")) == []


def test_wrong_rate_and_units(tmp_path):
    from sparsetrav.core.plugins import get_registry

    names = list(get_registry().get("robot", "pm01").joint_names)
    tmap = tmp_path / "map.yaml"
    tmap.write_text("joints:\n" + "".join(f"  J{i}: {n}\n" for i, n in enumerate(names)))
    runner = CliRunner()
    res = runner.invoke(cli, ["sysid", str(_bad_bag(tmp_path / "b1", rate_hz=100)),
                              "--topic-map", str(tmap), "--out", str(tmp_path / "o")])
    assert res.exit_code != 0 and "100.0 Hz" in res.output and "50 Hz" in res.output
    res = runner.invoke(cli, ["sysid", str(_bad_bag(tmp_path / "b2", degrees=True)),
                              "--topic-map", str(tmap), "--out", str(tmp_path / "o")])
    assert res.exit_code != 0 and "degrees" in res.output
    res = runner.invoke(cli, ["sysid", str(_bad_bag(tmp_path / "b3", seconds=3)),
                              "--topic-map", str(tmap), "--out", str(tmp_path / "o")])
    assert res.exit_code != 0 and "at least 8 s" in res.output
    assert not (tmp_path / "o").exists()
