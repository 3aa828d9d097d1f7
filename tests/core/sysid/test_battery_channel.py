"""The battery channel's closed-form replay equals stepping ``BatterySagModel``; its effects."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
import torch

from sparsetrav.core.actuation import BatterySagModel
from sparsetrav.core.logs import RobotLog
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sysid.channels import BatteryChannel
from sparsetrav.core.sysid.library import load_library


def _log(steps=120, seed=0) -> RobotLog:
    robot = get_registry().get("robot", "pm01")
    rng = np.random.default_rng(seed)
    j = len(robot.joint_names)
    t = np.arange(steps) * 0.02
    q = robot.joint_table(gains="stand").default_pos.numpy() + 0.1 * rng.standard_normal((steps, j))
    effort = 40.0 * rng.standard_normal((steps, j))  # heavy: the sag reaches the floor
    volts = 51.0 - 3.0 * rng.random(steps)
    return RobotLog(path=pathlib.Path("fake"), truncated=False, joint_names=robot.joint_names,
                    t0_ns=0, t=t, q=q, qd=rng.standard_normal((steps, j)), effort=effort,
                    cmd_t=t, cmd_q=q + 0.05, battery_t=t, voltage=volts)


@pytest.mark.parametrize("values", [{}, {"battery_sag": {"k_sag_scale": 1.4}},
                                    {"battery_recovery": {"t_rec_scale": 2.5}},
                                    {"battery_floor": {"v_min_shift": 12}},
                                    {"battery_nominal": {"v_nom_shift": -2.0}}],
                         ids=lambda v: next(iter(v), "baseline"))
def test_closed_form_equals_the_model_class(values):
    robot = get_registry().get("robot", "pm01")
    joints = robot.joint_table(gains="stand")
    log = _log()
    ch = BatteryChannel(log, robot.actuation(), joints, load_library())
    got = ch.residuals([values])[0]
    cfg = ch._config(values)
    model = BatterySagModel(cfg.battery, num_envs=1, joints=joints, dt=cfg.dt)
    model.voltage.fill_(float(log.voltage[0]))
    load = torch.from_numpy(ch._load_of(cfg, values).reshape(log.t.size, cfg.substeps))
    want = []
    for k in range(log.t.size):
        want.append(float(model.voltage[0]))
        for i in range(cfg.substeps):
            model.step(load[k, i].expand(1))
    np.testing.assert_allclose(got, np.array(want) - log.voltage, atol=1e-9)
    if values:  # each effect moves the prediction on this load
        assert np.abs(got - ch.residuals([{}])[0]).max() > 0.05


def test_floor_is_searched_in_whole_volts():
    p = load_library()["battery_floor"].params[0]
    assert p.integer and p.resolution == 1 and p.neutral == 0
