"""Student export (ONNX + TorchScript + metadata) and its loaders, against the torch step."""

import dataclasses
import json

import numpy as np
import pytest
import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.policy import (
    MetadataError,
    OnnxPolicy,
    PolicyMetadata,
    TorchScriptPolicy,
    check_compatible,
    load_policy,
)
from sparsetrav.perception.export import export_student
from sparsetrav.perception.student import PerceptiveStudent, StudentConfig

CFG = StudentConfig()
STEPS = 50
BATCH = 3


@pytest.fixture(scope="module")
def env():
    return make_env("traverse", 2, ["task.terrain_variants=2", "task.terrain_levels=1",
                                    "env.sim.nthread=1"])


@pytest.fixture(scope="module")
def student(env):
    torch.manual_seed(0)
    obs = CFG.obs.dummy_observations(64)
    model = PerceptiveStudent(obs, CFG.obs_groups(), "student", CFG.obs.num_actions,
                              **CFG.model_kwargs())
    model.update_normalization(obs)  # non-trivial normalizer statistics must travel along
    return model.eval()


@pytest.fixture(scope="module")
def exported(student, env, tmp_path_factory):
    return export_student(student, env, tmp_path_factory.mktemp("export"))


def _sequence(seed: int = 1):
    seq = CFG.obs.dummy_observations(BATCH, generator=torch.Generator().manual_seed(seed),
                                     leading=(STEPS,))
    return seq


def _reference(student, seq):
    h = torch.zeros(CFG.rnn_num_layers, BATCH, CFG.rnn_hidden_dim)
    out = []
    with torch.no_grad():
        for t in range(STEPS):
            action, h = student.step(student.cat_1d(seq[t]), seq[t]["lidar"], h)
            out.append((action.numpy(), h.numpy()))
    return out


@pytest.mark.parametrize("fmt", ["onnx", "torchscript"])
def test_export_matches_torch_over_50_steps_with_hidden_state(student, exported, fmt):
    policy = load_policy(exported[fmt])
    assert isinstance(policy, OnnxPolicy if fmt == "onnx" else TorchScriptPolicy)
    seq = _sequence()
    ref = _reference(student, seq)
    h = np.zeros((CFG.rnn_num_layers, BATCH, CFG.rnn_hidden_dim), dtype=np.float32)
    worst_a = worst_h = 0.0
    for t in range(STEPS):
        x = student.cat_1d(seq[t]).numpy()
        a, h = policy.step_state(x, seq[t]["lidar"].numpy(), h)
        worst_a = max(worst_a, float(np.abs(a - ref[t][0]).max()))
        worst_h = max(worst_h, float(np.abs(h - ref[t][1]).max()))
    assert worst_a < 1e-5 and worst_h < 1e-5, (worst_a, worst_h)
    # The hidden state really carries information: it moved away from zero.
    assert np.abs(ref[-1][1]).max() > 1e-2


def test_loader_act_keeps_state_and_reset_clears_it(student, exported):
    policy = load_policy(exported["metadata"].parent)  # the folder: ONNX by default
    seq = _sequence(seed=2)
    ref = _reference(student, seq)
    policy.reset(BATCH)
    for t in range(5):
        got = policy.act(seq[t]).numpy()
        np.testing.assert_allclose(got, ref[t][0], rtol=0, atol=1e-5)
    policy.reset(BATCH)
    np.testing.assert_allclose(policy.act(seq[0]).numpy(), ref[0][0], rtol=0, atol=1e-5)
    with pytest.raises(MetadataError, match="lidar"):
        policy.act(seq[0].exclude("lidar"))


def test_metadata_round_trip_and_content(exported, env):
    meta = PolicyMetadata.read(exported["metadata"])
    assert PolicyMetadata.from_dict(json.loads(json.dumps(meta.to_dict()))) == meta
    names = env.pipeline.joints.names
    assert meta.joint_names == tuple(names)
    assert meta.held_joints == ("J23_HEAD_YAW",)
    assert len(meta.action_joints) == 23 and "J23_HEAD_YAW" not in meta.action_joints
    np.testing.assert_allclose(meta.action_offset, env.action_offset.numpy())
    np.testing.assert_allclose(meta.kp, env.pipeline.joints.kp.numpy())
    assert meta.action_scale == tuple(env.action_scale.tolist())
    assert meta.control_rate_hz == pytest.approx(50.0)
    obs = meta.observation
    assert obs["groups"] == {"proprio": [300], "command": [3], "lidar": [36, 35, 4]}
    assert [f["name"] for f in obs["proprio_frame"]] == [
        "joint_pos_rel_default", "joint_vel", "gyro", "projected_gravity", "last_action"]
    assert sum(f["size"] for f in obs["proprio_frame"]) * obs["history"] == 300
    assert meta.lidar["range_gate"] == [0.3, 1.5] and meta.lidar["invalid_value"] == -1.0
    assert meta.lidar["refresh_hz"] == 10.0 and meta.lidar["grid_shape"] == [36, 35]
    assert meta.recurrent["hidden_size"] == CFG.rnn_hidden_dim
    check_compatible(meta, env)  # its own env passes
    import onnx

    model = onnx.load(str(exported["onnx"]))
    assert max(o.version for o in model.opset_import if o.domain in ("", "ai.onnx")) >= 17


def test_wrong_joint_order_is_refused_with_the_field_named(exported, env):
    meta = PolicyMetadata.read(exported["metadata"])
    names = list(meta.joint_names)
    names[0], names[6] = names[6], names[0]  # left and right hip pitch swapped
    bad = dataclasses.replace(meta, joint_names=tuple(names))
    with pytest.raises(MetadataError, match=r"joint_names.*index 0.*J06_HIP_PITCH_R"):
        check_compatible(bad, env)


def test_wrong_version_and_mismatched_student_are_refused(exported, student, tmp_path):
    data = PolicyMetadata.read(exported["metadata"]).to_dict()
    (tmp_path / "metadata.json").write_text(json.dumps({**data, "format_version": 99}))
    with pytest.raises(MetadataError, match="format_version"):
        PolicyMetadata.read(tmp_path)
    meta = PolicyMetadata.from_dict({**data, "lidar": {**data["lidar"], "grid_shape": [36, 48]}})
    with pytest.raises(MetadataError, match="grid_shape"):
        export_student(student, meta, tmp_path / "out", torchscript=False)


def test_exported_onnx_runs_in_the_sim2sim_suite(exported):
    """Loader + metadata check + validation env (other physics, validation lidar) together."""
    from sparsetrav.core.evaluate import Sim2SimConfig, ValidationProfile, run_parts

    policy = load_policy(exported["onnx"])
    cfg = Sim2SimConfig(trials=2, terrain_variants=1, parts=("traverse",),
                        part_overrides=("traverse.heights=[1.7]", "traverse.episode_s=0.2"),
                        profile=ValidationProfile(nthread=1))
    (row,) = run_parts(lambda env: policy, cfg)["traverse"]
    assert row["steps"] == 10 and row["counts"]["trials"] == 2
    assert policy.h.shape == (CFG.rnn_num_layers, 2, CFG.rnn_hidden_dim)
    assert np.abs(policy.h).max() > 0  # the state was carried through the episode
