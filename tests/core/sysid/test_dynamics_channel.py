"""The dynamics channel: windows rolled out from measured states reproduce the simulator.

Without sensor noise and model nuisances, a window started from the logged
state under the logged targets is the synthesizer's own simulation again, so
the true effect's residual is at solver round-off while the baseline's is not.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sparsetrav.core.logs import LogFormatError, read_log
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sysid.analyze import baseline_of
from sparsetrav.core.sysid.dynamics import DynamicsChannel, dynamics_model
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.synth import SynthConfig, synthesize
from sparsetrav.core.sysid.unexplained import find_unexplained

CLEAN = SynthConfig(duration_s=5.0, q_noise=0.0, qd_noise=0.0, effort_noise=0.0,
                    voltage_noise=0.0, q_quant=0.0, effort_quant=0.0, voltage_quant=0.0,
                    jitter_s=0.0, mass_error=0.0, armature_error=0.0)


def _channel(path, scene_xml=None):
    reg = get_registry()
    robot, base, joints = baseline_of(read_log(path), reg)
    log = read_log(path, expected_joints=robot.joint_names)
    model, note = dynamics_model(log, robot, scene_xml)
    assert model is not None, note
    return DynamicsChannel(log, base, joints, load_library(reg), model)


@pytest.mark.parametrize("truth", [
    {},
    {"joint_friction": {"coulomb": 1.0, "viscous": 0.3}},
    {"motor_zero_offset": {"offset": -0.03}},
    {"actuation_delay": {"steps": 2}},  # the drives' target history is pre-rolled
    {"pd_gain_mismatch": {"kp_scale": 1.1, "kd_scale": 0.7}},
], ids=lambda t: next(iter(t), "null"))
def test_replay_is_the_simulator(tmp_path, truth):
    ch = _channel(synthesize(tmp_path / "log", truth, seed=3, cfg=CLEAN))
    assert ch.starts.size >= 4 and ch.starts.min() >= 10  # after the delay history fills
    base, true = np.abs(ch.residuals([{}, truth])).max(axis=1)
    # Round-off of the constraint solver's warm start (the log's run had its own): < 1e-5 rad.
    assert true < 1e-5
    if truth:
        assert base > 100 * true, f"the effect moved nothing: {base:.2e}"


def test_free_responses_are_not_structure(tmp_path):
    """A start-state error's response is removed exactly; a constant offset is not."""
    ch = _channel(synthesize(tmp_path / "log", {}, seed=4, cfg=CLEAN))
    r0 = ch.residuals([{}])[0]
    q0 = ch._q0.clone()
    ch._q0 = q0 + 2e-3  # every window starts 2 mrad off: a pure free response
    shifted = ch.residuals([{}])[0]
    ch._q0 = q0
    assert np.abs(shifted - r0).max() > 1e-3
    rest = ch.structure_residual(shifted - r0)
    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))  # noqa: E731
    # Not exact: the joints' own Coulomb friction makes the response to 2 mrad not
    # twice that to the basis's 1 mrad (5%; exact, 1e-15, at 1 mrad itself).
    assert rms(rest) < 0.15 * rms(shifted - r0)
    const = np.where(ch.joint < 24, 1e-3, 0.0)  # a position offset is no free response
    assert rms(ch.structure_residual(const)) > 0.3 * rms(const)


def test_replay_noise_is_not_reported_as_structure(tmp_path):
    """Sensor noise only (no model error): the noisy start states ring the legs, which the
    plain noise-floor test calls structure; the free-response removal does not."""
    cfg = SynthConfig(duration_s=10.0, mass_error=0.0, armature_error=0.0)
    ch = _channel(synthesize(tmp_path / "log", {}, seed=7, cfg=cfg))
    r = ch.residuals([{}])[0]
    assert find_unexplained("dynamics", r, ch.times, ch.joint, ch.row_names)  # raw: flagged
    assert not find_unexplained("dynamics", ch.structure_residual(r), ch.times, ch.joint,
                                ch.row_names)


def test_floating_base_needs_a_stand(tmp_path):
    path = synthesize(tmp_path / "log", {}, seed=5, cfg=CLEAN)
    robot = get_registry().get("robot", "pm01")
    floating = robot.factory(robot.default_config()).to_xml()
    log = read_log(path, expected_joints=robot.joint_names)
    log.config["stand"] = False
    model, note = dynamics_model(log, robot, floating)
    assert model is None and "free joint" in note and "stand: true" in note
    log.config["stand"] = True  # on a stand the base is welded where the scene puts it
    model, _ = dynamics_model(log, robot, floating)
    assert not np.any(model.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
    model, note = dynamics_model(log, robot, "<mujoco><worldbody/></mujoco>")
    assert model is not None  # no robot in that scene, but the log says stand: its stand
    log.config["stand"] = False
    model, note = dynamics_model(log, robot, "<mujoco><worldbody/></mujoco>")
    assert model is None and "lacks the robot's joints" in note and "--scene" in note
    model, note = dynamics_model(log, robot, "<mujoco><bad")
    assert model is None and "does not compile" in note


def test_too_few_clean_windows_named(tmp_path):
    path = synthesize(tmp_path / "log", {}, seed=6, cfg=CLEAN)
    robot = get_registry().get("robot", "pm01")
    _, base, joints = baseline_of(read_log(path), get_registry())
    log = read_log(path, expected_joints=robot.joint_names)
    log.q[::5] = np.nan  # a NaN in every window
    model, _ = dynamics_model(log, robot)
    with pytest.raises(LogFormatError, match=r"dynamics windows.*NaN joint states"):
        DynamicsChannel(log, base, joints, load_library(), model)
