"""Joint actuator table validation and the actuation plugin specs."""

import dataclasses

import pytest
import torch

from sparsetrav.core.actuation import (
    ACTUATOR_MODEL_SPECS,
    ActuatorLimitModel,
    JointActuatorTable,
)
from sparsetrav.core.plugins import ActuatorModelSpec


def _fields(num_joints: int = 2) -> dict:
    return dict(
        names=tuple(f"j{i}" for i in range(num_joints)),
        stall_torque=[10.0] * num_joints,
        effort_limit=[10.0] * num_joints,
        no_load_speed=[5.0] * num_joints,
        kp=[1.0] * num_joints,
        kd=[0.1] * num_joints,
        default_pos=[0.0] * num_joints,
        pos_lower=[-1.0] * num_joints,
        pos_upper=[1.0] * num_joints,
        thermal_mask=[True] * num_joints,
        ankle_mask=[False] * num_joints,
    )


def test_table_accepts_sequences_and_moves():
    table = JointActuatorTable(**_fields())
    assert table.num_joints == len(table) == 2 and table.dtype == torch.float64
    assert table.to(dtype=torch.float32).kp.dtype == torch.float32
    assert table.to(dtype=torch.float32).thermal_mask.dtype == torch.bool
    assert table.index(["j1", "j0"]) == [1, 0]
    assert table.mask(["j1"]).tolist() == [False, True]


@pytest.mark.parametrize("field", ["kp", "effort_limit", "thermal_mask", "pos_upper"])
def test_length_mismatch_names_the_field(field):
    fields = _fields()
    fields[field] = fields[field][:1]
    with pytest.raises(ValueError, match=rf"JointActuatorTable\.{field} .*one value per joint"):
        JointActuatorTable(**fields)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("effort_limit", [10.0, 0.0], r"effort_limit must be > 0.*\['j1'\]"),
        ("kd", [-1.0, 0.1], r"kd must be >= 0.*\['j0'\]"),
        ("pos_lower", [-1.0, 2.0], r"pos_lower must be below pos_upper.*\['j1'\]"),
        ("default_pos", [0.0, 1.5], r"default_pos lies outside.*\['j1'\]"),
        ("no_load_speed", [5.0, float("inf")], r"no_load_speed has non-finite.*\['j1'\]"),
        ("thermal_mask", [1.0, 0.0], r"thermal_mask must be booleans"),
        ("names", ("a", "a"), r"duplicates \['a'\]"),
    ],
)
def test_bad_values_are_reported_with_field_and_joint(field, value, message):
    fields = _fields()
    fields[field] = value
    with pytest.raises((ValueError, TypeError), match=message):
        JointActuatorTable(**fields)


def test_unknown_joint_name():
    with pytest.raises(KeyError, match="nope"):
        JointActuatorTable(**_fields()).index("nope")


def test_specs_build_every_model():
    names = [spec.name for spec in ACTUATOR_MODEL_SPECS]
    assert names == ["pd", "dc_motor", "battery_sag", "thermal", "target_filter",
                     "actuator_offsets", "actuation_delay"]
    table = JointActuatorTable(**_fields(3))
    for spec in ACTUATOR_MODEL_SPECS:
        assert isinstance(spec, ActuatorModelSpec) and dataclasses.is_dataclass(spec.config)
        model = spec.factory(spec.default_config(), num_envs=3, joints=table)
        assert isinstance(model, ActuatorLimitModel) and model.enabled
        model.reset(torch.tensor([1]))
        for name, tensor in model.per_env_parameters().items():
            assert tensor.shape[0] == 3, name
        for name, tensor in model.state_tensors().items():
            env_axis = 1 if name == "history" else 0  # the delay's ring is (steps + 1, N, J)
            assert tensor.shape[env_axis] == 3, name


