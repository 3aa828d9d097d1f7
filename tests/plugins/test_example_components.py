"""The example plugin's encoder and actuator-limit model are chosen by name, in config and on
the command line, like the built-in ones (``sparsetrav_example_task.components``)."""

from __future__ import annotations

import json

import torch
from click.testing import CliRunner

from sparsetrav.cli.distill_cmd import distill as distill_cmd
from sparsetrav.cli.env_cmd import env as env_cmd
from sparsetrav.cli.plugins_cmd import plugins as plugins_cmd
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.plugins import get_registry

EXAMPLE = "sparsetrav-example-task"
CAP_NM = 4.0
ROLLOUT = ["task.lidar=false", "env.seed=3"]


def test_both_are_registered_from_the_example_distribution():
    reg = get_registry()
    assert reg.registration("encoder", "mean_pool").provider.distribution == EXAMPLE
    assert reg.registration("actuator_model", "torque_cap").provider.distribution == EXAMPLE


# -- the encoder ---------------------------------------------------------------------------

def test_the_plugin_encoder_builds_a_student_that_runs():
    from sparsetrav_example_task.components import MeanPoolEncoder

    from sparsetrav.core.learn.distill.distill_config import DistillConfig
    from sparsetrav.core.learn.distill.runner import build_student
    from sparsetrav.perception.student.config import StudentObsConfig

    obs = StudentObsConfig().dummy_observations(3, generator=torch.Generator().manual_seed(0))
    cfg = DistillConfig(task="ducking", encoder="mean_pool",
                        student_kwargs={"encoder_cfg": {"features": 5}})
    student = build_student(cfg, obs, 23)
    assert isinstance(student.fusion.encoder, MeanPoolEncoder)
    assert student.fusion.encoder.feature_dim == 5
    actions = student(obs)
    assert actions.shape == (3, 23) and torch.isfinite(actions).all()


def test_distill_takes_both_by_name_for_a_one_iteration_run_and_exports(tmp_path):
    from sparsetrav.core.config import load_yaml
    from sparsetrav.core.learn.distill.distill_config import DistillConfig
    from sparsetrav.core.learn.teacher import train_teacher
    from sparsetrav.core.learn.train_config import TrainConfig

    teacher = train_teacher(TrainConfig(task="ducking", num_envs=2, iterations=1,
                                        num_steps_per_env=4, task_overrides=("lidar=false",)),
                            tmp_path / "teacher", progress=False)["run_dir"]
    tiny = [x for kv in ("num_steps_per_env=4", "gradient_length=4", "distill_iterations=1",
                         "warmup_iterations=0", "ppo_iterations=0") for x in ("--set", kv)]
    result = CliRunner().invoke(distill_cmd, [
        "--task", "ducking", "--teacher", f"ducking={teacher}", "--encoder", "mean_pool",
        "--actuator-model", "torque_cap", "--num-envs", "4", "--out", str(tmp_path / "d"),
        *tiny])
    assert result.exit_code == 0, result.output
    (run,) = (tmp_path / "d").iterdir()
    cfg = load_yaml(DistillConfig, run / "config.yaml")
    assert cfg.encoder == "mean_pool" and "actuator_models=[torque_cap]" in cfg.env_overrides
    ck = torch.load(run / "model_0.pt", weights_only=False)
    assert "fusion.encoder.linear.weight" in ck["student_state_dict"]
    assert {"policy.onnx", "policy.ts"} <= {p.name for p in (run / "export").iterdir()}


def test_an_unknown_encoder_fails_in_one_line_listing_the_registered_ones():
    result = CliRunner().invoke(distill_cmd, ["--task", "ducking", "--teacher", "ducking=x",
                                              "--encoder", "transformer"])
    assert result.exit_code == 2
    line = next(ln for ln in result.output.splitlines() if "transformer" in ln)
    assert all(name in line for name in ("ame2", "blind", "cnn", "mlp", "mean_pool"))


# -- the actuator-limit model --------------------------------------------------------------

def _rollout(overrides: list[str], steps: int = 6):
    env = make_env("ducking", 2, [*ROLLOUT, *overrides])
    gen = torch.Generator().manual_seed(1)
    for _ in range(steps):
        env.step(0.5 * torch.randn(2, env.num_actions, generator=gen))
        yield env


def test_the_plugin_model_caps_the_torque_the_way_its_formula_says():
    default_peak = max(float(env.pipeline.applied_torque.abs().max()) for env in _rollout([]))
    assert default_peak > CAP_NM  # so the cap has something to do
    bound = 0
    for env in _rollout(["env.actuator_models=[torque_cap]",
                         f"env.actuator_model_overrides=[torque_cap.limit_nm={CAP_NM}]"]):
        cap = env.pipeline.models["torque_cap"]
        assert env.pipeline.torque_limits == [cap] and cap.params.limit_nm == CAP_NM
        # The effort clip after the cap is wider than the cap on every joint.
        assert (env.pipeline.joints.effort_limit > CAP_NM).all()
        # The last substep's torque: what the stage was given, clamped to ±limit_nm.
        assert torch.equal(env.pipeline.applied_torque, cap.seen.clamp(-CAP_NM, CAP_NM))
        bound += int((cap.seen.abs() > CAP_NM).sum())
    assert bound > 0


def test_env_rollout_takes_the_plugin_model_by_name(tmp_path):
    args = ["rollout", "ducking", "--num-envs", "2", "--steps", "2", "--out", str(tmp_path),
            "--set", "task.lidar=false"]
    result = CliRunner().invoke(env_cmd, [*args, "--actuator-model", "torque_cap"])
    assert result.exit_code == 0, result.output
    bad = CliRunner().invoke(env_cmd, [*args, "--actuator-model", "pd"])
    assert bad.exit_code == 2
    line = next(ln for ln in bad.output.splitlines() if "'pd'" in ln)
    assert "torque_cap" in line


def test_a_built_in_stage_named_in_config_fails_in_one_line():
    result = CliRunner().invoke(env_cmd, ["rollout", "ducking", "--steps", "1",
                                          "--set", "env.actuator_models=[dc_motor]"])
    assert result.exit_code == 1
    line = next(ln for ln in result.output.splitlines() if "dc_motor" in ln)
    assert "built-in stage" in line and "torque_cap" in line


# -- the report ----------------------------------------------------------------------------

def test_plugins_says_where_each_kind_is_chosen():
    result = CliRunner().invoke(plugins_cmd, [])
    assert result.exit_code == 0
    out = result.output
    assert "where each kind is chosen:" in out
    assert "encoder: distill's student encoder (encoder=NAME / distill --encoder NAME)" in out
    assert "actuator_model:" in out and "--actuator-model" in out
    only = CliRunner().invoke(plugins_cmd, ["--kind", "encoder"])
    assert "mean_pool" in only.output and "actuator_model:" not in only.output
    data = json.loads(CliRunner().invoke(plugins_cmd, ["--json"]).output)
    assert set(data["uses"]) == {r["kind"] for r in data["plugins"]}
    assert data["uses"]["encoder"].startswith("distill's student encoder")
