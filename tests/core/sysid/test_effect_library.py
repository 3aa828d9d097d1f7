"""The effect library: registered names, neutral = baseline bit for bit, bounds, extension files."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest
import torch

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sysid.extension import ExtensionError, ModelExtension, load_extension
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.stand import build_stand_spec

ACTUATION_NAMES = {"battery_sag", "thermal_derating", "torque_scale", "torque_bias",
                   "motor_zero_offset", "joint_friction", "actuation_delay", "pd_gain_mismatch",
                   "battery_recovery", "battery_floor", "battery_nominal"}


def _pm01():
    return get_registry().get("robot", "pm01")


def _run(cfg, steps=30, n=3):
    robot = _pm01()
    pipe = ActuationPipeline(cfg, num_envs=n, joints=robot.joint_table())
    gen = torch.Generator().manual_seed(0)
    out = []
    for _ in range(steps):
        targets = pipe.joints.default_pos + 0.3 * torch.randn(n, 24, generator=gen,
                                                              dtype=torch.float64)
        pipe.set_targets(targets)
        for _ in range(4):
            q = pipe.joints.default_pos + 0.2 * torch.randn(n, 24, generator=gen,
                                                            dtype=torch.float64)
            qd = torch.randn(n, 24, generator=gen, dtype=torch.float64)
            out.append(pipe.torque(q, qd).clone())
    return torch.stack(out), pipe


def test_names_registered_through_the_hook():
    assert set(load_library()) >= ACTUATION_NAMES


@pytest.mark.parametrize("name", sorted(ACTUATION_NAMES))
def test_neutral_reproduces_the_baseline_bit_for_bit(name):
    effect = load_library()[name]
    base = _pm01().actuation()
    if effect.apply_actuation is not None:
        neutral = effect.apply_actuation(base, effect.neutral())
        a, _ = _run(base)
        b, _ = _run(neutral)
        assert torch.equal(a, b)
    if effect.apply_model is not None:
        model = build_stand_spec(_pm01()).compile()
        before = (model.dof_frictionloss.copy(), model.dof_damping.copy())
        effect.apply_model(model, effect.neutral(), list(range(model.nv)))
        assert np.array_equal(before[0], model.dof_frictionloss)
        assert np.array_equal(before[1], model.dof_damping)


@pytest.mark.parametrize("name", sorted(ACTUATION_NAMES))
def test_bounds_rejected_with_the_field_named(name):
    effect = load_library()[name]
    p = effect.params[0]
    with pytest.raises(ValueError, match=rf"{p.name}=.*outside its bounds"):
        effect.check({p.name: p.high + 1.0})
    with pytest.raises(ValueError, match="unknown parameter"):
        effect.check({"nope": 1.0})


def test_effects_change_the_pipeline_as_documented():
    lib, base = load_library(), _pm01().actuation()
    a, _ = _run(base)
    scaled, _ = _run(lib["torque_scale"].apply_actuation(base, {"scale": 1.1}))
    # First substep only: later ones differ through the battery (more torque, more sag).
    free = a[0].abs() < 0.8 * 61  # far from every effort clip and envelope
    assert torch.allclose(scaled[0][free], 1.1 * a[0][free])
    delayed = dataclasses.replace(base, delay=dataclasses.replace(base.delay, steps=2))
    pipe = ActuationPipeline(delayed, num_envs=1, joints=_pm01().joint_table())
    seq = [pipe.joints.default_pos + 0.01 * i for i in range(4)]
    latched = []
    for t in seq:
        pipe.set_targets(t.view(1, -1))
        latched.append(pipe.targets.clone())
    assert torch.equal(latched[3], seq[1].view(1, -1))
    hot = lib["thermal_derating"].apply_actuation(base, {"derating": 0.5})
    pipe = ActuationPipeline(hot, num_envs=1, joints=_pm01().joint_table())
    pipe.thermal_model.state[:, pipe.joints.thermal_mask] = 1.0  # non-thermal joints stay 0
    pipe.set_targets(pipe.joints.default_pos.view(1, -1) + 0.01)
    tau = pipe.torque(pipe.joints.default_pos.view(1, -1), torch.zeros(1, 24, dtype=torch.float64))
    ref = ActuationPipeline(base, num_envs=1, joints=_pm01().joint_table())
    ref.set_targets(ref.joints.default_pos.view(1, -1) + 0.01)
    tau0 = ref.torque(ref.joints.default_pos.view(1, -1), torch.zeros(1, 24, dtype=torch.float64))
    mask = ref.joints.thermal_mask
    assert torch.allclose(tau[0, mask], 0.5 * tau0[0, mask])
    assert torch.equal(tau[0, ~mask], tau0[0, ~mask])


def test_extension_roundtrip_and_apply(tmp_path):
    lib = load_library()
    ext = ModelExtension(((lib["torque_scale"], {"scale": 1.2}),
                          (lib["joint_friction"], {"coulomb": 0.5, "viscous": 0.1})))
    path = tmp_path / "fitted.yaml"
    path.write_text(ext.to_yaml("log"))
    back = load_extension(path)
    cfg = back.apply_actuation(_pm01().actuation())
    assert cfg.offsets.torque_scale == 1.2
    model = build_stand_spec(_pm01()).compile()
    before = model.dof_frictionloss.copy()
    back.apply_model(model, _pm01().joint_names)
    # Added to the robot's own joint friction (the PM-01 model has some).
    assert np.allclose(model.dof_frictionloss, before + 0.5) and isinstance(model, mujoco.MjModel)
    path.write_text(path.read_text().replace("torque_scale", "torque_scal"))
    with pytest.raises(ExtensionError, match=r"torque_scal.*valid names"):
        load_extension(path)
    with pytest.raises(ExtensionError, match="no such file"):
        load_extension(tmp_path / "missing.yaml")


def test_env_applies_the_extension(tmp_path):
    """``env.model_extension`` (what ``train --model-extension`` sets) reaches the env's models."""
    from sparsetrav.core.env.factory import make_env

    lib = load_library()
    path = tmp_path / "fitted.yaml"
    path.write_text(ModelExtension(((lib["torque_bias"], {"bias": 0.5}),
                                    (lib["joint_friction"], {"coulomb": 0.3, "viscous": 0.0}))
                                   ).to_yaml())
    env = make_env("brachiate", 1, overrides=["task.lidar=false",
                                              f"env.model_extension={path}"])
    # The reset DR draws the bias about the fitted nominal (±1 N·m by default).
    bias = env.pipeline.offsets.torque_bias
    assert env.pipeline.offsets.params.torque_bias == 0.5
    assert bool(((bias >= -0.5) & (bias <= 1.5)).all()) and float(bias.mean()) > 0.2
    dof = [env.model.jnt_dofadr[env.model.joint(n).id] for n in _pm01().joint_names]
    stand = build_stand_spec(_pm01()).compile()
    own = [stand.jnt_dofadr[stand.joint(n).id] for n in _pm01().joint_names]
    assert np.allclose(env.model.dof_frictionloss[dof], stand.dof_frictionloss[own] + 0.3)


def test_render_and_evaluate_take_the_extension(tmp_path):
    """``render --model-extension`` and ``evaluate --model-extension`` simulate the fitted model."""
    from sparsetrav.core.evaluate.profile import ValidationProfile
    from sparsetrav.core.scene_hold import HoldConfig, hold_scene

    lib = load_library()
    path = tmp_path / "fitted.yaml"
    path.write_text(ModelExtension(((lib["joint_friction"], {"coulomb": 0.3, "viscous": 0.0}),
                                    )).to_yaml())
    base_model, _ = hold_scene(HoldConfig(seconds=0.02), progress=False)
    model, _ = hold_scene(HoldConfig(seconds=0.02, model_extension=str(path)), progress=False)
    dof = [model.jnt_dofadr[model.joint(n).id] for n in _pm01().joint_names]
    assert np.allclose(model.dof_frictionloss[dof], base_model.dof_frictionloss[dof] + 0.3)
    cfg = ValidationProfile(model_extension=str(path)).env_config(num_envs=2)
    assert cfg.model_extension == str(path)

    from click.testing import CliRunner

    from sparsetrav.cli.main import cli

    bad = tmp_path / "bad.yaml"
    bad.write_text("effects: []\n")
    for args in (["render", "--seconds", "0.02", "--out", str(tmp_path / "r")],
                 ["evaluate", "zero", "--trials", "1", "--out", str(tmp_path / "e")]):
        result = CliRunner().invoke(cli, [*args, "--model-extension", str(bad)])
        assert result.exit_code != 0 and "not a model extension" in result.output
