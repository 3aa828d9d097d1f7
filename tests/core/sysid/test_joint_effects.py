"""Per-joint effects and the sub-step latency (issue 22 items 1-2): replay algebra and naming.

The replay checks are closed forms (a per-joint scale is the scalar scale on that
joint's rows and nothing elsewhere; the zero-order hold's command index); the
naming checks run the finder on logs of the independent generator (``indepgen``),
so their data is not the finder's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
import yaml

from sparsetrav.core.logs import read_log
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sysid.analyze import baseline_of, extension_of
from sparsetrav.core.sysid.channels import ActuatorChannel, delayed_index, latency_substeps
from sparsetrav.core.sysid.extension import ExtensionError, load_extension
from sparsetrav.core.sysid.finder import find_effects
from sparsetrav.core.sysid.joint_effects import parent_name, per_joint_effects
from sparsetrav.core.sysid.library import load_library

BASE = load_library()
KNEE = "J03_KNEE_PITCH_L"


def _channel(path):
    log = read_log(path)
    robot, base, joints = baseline_of(log, get_registry())
    log = read_log(path, expected_joints=robot.joint_names)
    base = dataclasses.replace(base, target_filter=dataclasses.replace(base.target_filter,
                                                                       enabled=False))
    library = {**BASE, **per_joint_effects(BASE, log.joint_names)}
    return ActuatorChannel(log, base, joints, library), library, base


def test_zero_order_hold_index():
    k = torch.tensor([10])
    # 30 ms at 4 substeps of 5 ms: substeps 0-1 still hold the command of k-2, 2-3 of k-1.
    assert [int(delayed_index(k, i, torch.tensor([6]), 4)) for i in range(4)] == [8, 8, 9, 9]
    assert [int(delayed_index(k, i, torch.tensor([8]), 4)) for i in range(4)] == [8] * 4
    assert [int(delayed_index(k, i, torch.tensor([0]), 4)) for i in range(4)] == [10] * 4
    assert int(delayed_index(torch.tensor([0]), 0, torch.tensor([5]), 4)) == 0  # before the log


def test_latency_in_substeps():
    robot = get_registry().get("robot", "pm01")
    cfg = BASE["actuation_delay"].apply_actuation(robot.actuation(), {"steps": 2})
    early = {"actuation_delay_early": {"early": 2}}
    assert latency_substeps(cfg, BASE, early) == 2 * cfg.substeps - 2
    assert latency_substeps(cfg, BASE, {}) is None  # whole steps: the delay model itself
    assert latency_substeps(robot.actuation(), BASE, early) is None  # no delay to arrive early


def test_per_joint_scale_is_the_scalar_on_its_joint_alone(indep_log):
    channel, _, _ = _channel(indep_log({}, seed=2, duration=8.5))
    j = channel.log.joint_names.index(KNEE)
    base, scalar, one = channel.residuals([{}, {"torque_scale": {"scale": 0.85}},
                                           {f"torque_scale@{KNEE}": {"scale": 0.85}}])
    mine = channel.joint == j
    np.testing.assert_allclose(one[mine], scalar[mine], atol=1e-9)
    np.testing.assert_array_equal(one[~mine], base[~mine])
    assert np.abs(one[mine] - base[mine]).max() > 1.0  # N·m: it acts


def test_one_knee_torque_constant_named_per_joint(indep_log):
    """The independent generator's knee at 0.85 (a scalar over 24 drives fitted it badly
    and was withdrawn): named ``torque_scale@<knee>``, value within 15 %."""
    channel, library, _ = _channel(indep_log({"drive": {"scale": {KNEE: 0.85}}}, seed=3,
                                             duration=8.5))
    result = find_effects({"actuator": channel}, library)
    named = [a.effect.name for a in result.accepted]
    assert named == [f"torque_scale@{KNEE}"], named
    assert result.accepted[0].values["scale"] == pytest.approx(0.85, abs=0.15 * 0.15)


@pytest.mark.benchmark  # the default run's null logs go through analyze_log (test_hidden_effects)
def test_null_log_names_no_per_joint_effect(indep_log):
    channel, library, _ = _channel(indep_log({}, seed=4, duration=8.5))
    result = find_effects({"actuator": channel}, library)
    assert [a.effect.name for a in result.accepted] == []


def test_extension_keeps_per_joint_actuation_replay_only(tmp_path):
    from sparsetrav.core.sysid.finder import Accepted, FinderResult

    library = {**BASE, **per_joint_effects(BASE, [KNEE, "J16_ELBOW_PITCH_L"])}
    acc = [Accepted(library[f"torque_scale@{KNEE}"], {"scale": 0.85}, {}, {}, 0.0),
           Accepted(library["joint_friction@J16_ELBOW_PITCH_L"],
                    {"coulomb": 1.5, "viscous": 0.3}, {}, {}, 0.0)]
    ext = extension_of(FinderResult(accepted=acc, candidates=[], states={}))
    data = yaml.safe_load(ext.to_yaml())
    assert [e["name"] for e in data["effects"]] == ["joint_friction@J16_ELBOW_PITCH_L"]
    assert [e["name"] for e in data["replay_only"]] == [f"torque_scale@{KNEE}"]
    path = tmp_path / "fitted.yaml"
    path.write_text(ext.to_yaml())
    loaded = load_extension(path)
    assert [parent_name(e.name) for e, _ in loaded.effects] == ["joint_friction"]
    robot = get_registry().get("robot", "pm01")
    from sparsetrav.core.sysid.stand import build_stand_spec

    model = build_stand_spec(robot).compile()
    before = model.dof_frictionloss.copy()
    loaded.apply_model(model, robot.joint_names)
    changed = np.flatnonzero(model.dof_frictionloss != before)
    assert changed.tolist() == [model.jnt_dofadr[model.joint("J16_ELBOW_PITCH_L").id]]
    assert model.dof_frictionloss[changed[0]] - before[changed[0]] == pytest.approx(1.5)
    path.write_text(yaml.safe_dump({"sparsetrav_model_extension": 1, "effects": [
        {"name": f"torque_scale@{KNEE}", "params": {"scale": 0.85}}]}))
    with pytest.raises(ExtensionError, match=r"effects\[0\].name=.*replay_only"):
        load_extension(path)


def test_sub_step_latency_is_where_battery_and_windows_fit_best(indep_log):
    """30 ms of command latency in the independent generator's drives (2 control steps
    less 2 substeps): the battery load and the dynamics windows replayed with
    ``actuation_delay`` 2 fit best at ``early`` = 2 of 0-3."""
    from sparsetrav.core.sysid.channels import BatteryChannel
    from sparsetrav.core.sysid.dynamics import DynamicsChannel, dynamics_model

    path = indep_log({"drive": {"latency_s": 0.03}}, seed=2, duration=8.5)
    actuator, library, base = _channel(path)
    log, joints = actuator.log, actuator.joints
    robot = get_registry().get("robot", "pm01")
    model, note = dynamics_model(log, robot)
    assert model is not None, note
    cands = [{"actuation_delay": {"steps": 2}, "actuation_delay_early": {"early": e}}
             for e in range(4)]
    for channel in (BatteryChannel(log, base, joints, library),
                    DynamicsChannel(log, base, joints, library, model)):
        rms = np.sqrt(np.mean(channel.residuals(cands) ** 2, axis=1))
        assert int(np.argmin(rms)) == 2, (channel.name, rms)
        assert rms[2] < 0.7 * min(rms[1], rms[3]), (channel.name, rms)
