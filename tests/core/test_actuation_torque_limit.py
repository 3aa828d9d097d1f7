"""Torque-limit models chosen by name: built from the registry, placed before the effort clip,
and the default pipeline untouched; bad names and overrides fail in one line."""

from __future__ import annotations

import dataclasses
import types

import pytest
import torch

from sparsetrav.core.actuation import (
    ACTUATOR_MODEL_SPECS,
    BUILTIN_STAGES,
    ActuationConfig,
    ActuationPipeline,
    JointActuatorTable,
    TorqueLimitModel,
)
from sparsetrav.core.actuation.torque_limit import check_model_names
from sparsetrav.core.plugins import ActuatorModelSpec, Provider, Registry, hookimpl

N, J = 4, 3


def _table() -> JointActuatorTable:
    return JointActuatorTable(
        names=("hip", "ankle", "elbow"), stall_torque=[100.0, 60.0, 40.0],
        effort_limit=[120.0, 60.0, 40.0], no_load_speed=[10.0, 20.0, 30.0],
        kp=[300.0, 100.0, 50.0], kd=[5.0, 2.0, 1.0], default_pos=[0.0, 0.1, -0.2],
        pos_lower=[-1.0, -0.5, -2.0], pos_upper=[1.0, 0.5, 0.5],
        thermal_mask=[False, True, True], ankle_mask=[False, True, False])


@dataclasses.dataclass(frozen=True)
class ScaleParams:
    enabled: bool = True
    factor: float = 0.5


class Scale(TorqueLimitModel):
    """tau <- factor * tau."""

    params_type = ScaleParams

    def _allocate(self) -> None:
        pass

    def _refresh(self) -> None:
        pass

    def reset(self, env_ids=None) -> None:
        pass

    def limit(self, tau, q, qd) -> None:
        tau.mul_(self.params.factor)


def _registry(*specs: ActuatorModelSpec) -> Registry:
    reg = Registry()
    plugin = types.SimpleNamespace(
        register_actuator_models=hookimpl(lambda: [*ACTUATOR_MODEL_SPECS, *specs]))
    plugin.register_actuator_models.__name__ = "register_actuator_models"
    reg.add_plugin(plugin, Provider("test", "test-dist", "0"))
    return reg


SCALE = ActuatorModelSpec("scale", "tau * factor", config=ScaleParams, factory=Scale)


def _torques(config: ActuationConfig, registry: Registry | None = None) -> torch.Tensor:
    gen = torch.Generator().manual_seed(0)
    targets, q = (0.5 * torch.randn(N, J, generator=gen, dtype=torch.float64) for _ in range(2))
    qd = 8.0 * torch.randn(N, J, generator=gen, dtype=torch.float64)
    pipe = ActuationPipeline(config, num_envs=N, joints=_table(), registry=registry)
    pipe.set_targets(targets)
    return torch.stack([pipe.torque(q, qd).clone() for _ in range(3)])


def test_builtin_stages_are_the_registered_specs_and_the_pipeline_models():
    pipe = ActuationPipeline(num_envs=1, joints=_table())
    assert tuple(pipe.models) == BUILTIN_STAGES == tuple(s.name for s in ACTUATOR_MODEL_SPECS)
    assert pipe.torque_limits == []


def test_a_named_model_acts_before_the_effort_clip_in_the_pipeline():
    reg = _registry(SCALE)
    plain = ActuationConfig().all_disabled()
    base = _torques(plain, reg)
    scaled = _torques(dataclasses.replace(plain, models=("scale",),
                                          model_overrides=("scale.factor=0.25",)), reg)
    effort = torch.tensor([120.0, 60.0, 40.0], dtype=torch.float64)
    # Plain PD: tau = clip(0.25 * pd, ±effort); base = clip(pd, ±effort).
    unclipped = base.abs() < effort
    assert unclipped.any() and (base[unclipped] != 0).any()
    assert torch.equal(scaled[unclipped], 0.25 * base[unclipped])
    assert (scaled.abs() <= effort).all()


def test_a_disabled_named_model_is_neutral_and_in_models():
    reg = _registry(SCALE)
    cfg = dataclasses.replace(ActuationConfig(), models=("scale",),
                              model_overrides=("scale.enabled=false",))
    assert torch.equal(_torques(cfg, reg), _torques(ActuationConfig(), reg))
    pipe = ActuationPipeline(cfg, num_envs=1, joints=_table(), registry=reg)
    assert isinstance(pipe.models["scale"], Scale) and pipe.torque_limits == [pipe.models["scale"]]


def test_all_disabled_drops_the_named_models():
    cfg = dataclasses.replace(ActuationConfig(), models=("scale",), model_overrides=("scale.x=1",))
    assert cfg.all_disabled().models == () and cfg.all_disabled().model_overrides == ()


@pytest.mark.parametrize(("models", "overrides", "message"), [
    (("nope",), (), "no actuator model named 'nope'; registered: scale"),
    (("pd",), (), "'pd' is a built-in stage"),
    (("scale", "scale"), (), "a model may be named once"),
    (("scale",), ("other.factor=1",), "<model>.<field>=<value> with <model> one of ['scale']"),
    (("scale",), ("scale.factr=1",), "did you mean 'scale.factor'?"),
    ((), ("scale.factor=1",), "no model is named"),
])
def test_bad_names_and_overrides_fail_in_one_line(models, overrides, message):
    cfg = dataclasses.replace(ActuationConfig(), models=models, model_overrides=overrides)
    with pytest.raises(ValueError) as info:
        ActuationPipeline(cfg, num_envs=1, joints=_table(), registry=_registry(SCALE))
    text = str(info.value)
    assert message in text and "\n" not in text


def test_a_factory_that_builds_no_torque_limit_model_is_refused():
    wrong = ActuatorModelSpec("wrong", "a PD", config=ACTUATOR_MODEL_SPECS[0].config,
                              factory=ACTUATOR_MODEL_SPECS[0].factory)
    cfg = dataclasses.replace(ActuationConfig(), models=("wrong",))
    with pytest.raises(TypeError, match=r"must be a sparsetrav\.core\.actuation\.TorqueLimitModel"):
        ActuationPipeline(cfg, num_envs=1, joints=_table(), registry=_registry(wrong))


def test_model_names_must_be_a_tuple_of_str():
    with pytest.raises(TypeError, match=r"ActuationConfig\.models must be a tuple of str"):
        ActuationConfig(models=["scale"])
    check_model_names((), "unused", _registry())  # nothing named: nothing to look up
