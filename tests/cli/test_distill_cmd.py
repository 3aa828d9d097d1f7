"""`sparsetrav distill` end to end on tiny teacher runs: three stages, checkpoints, curve;
clear errors for a missing or incompatible teacher."""

from __future__ import annotations

import csv

import pytest
import torch
from click.testing import CliRunner

from sparsetrav.cli.distill_cmd import distill
from sparsetrav.core.config import load_yaml
from sparsetrav.core.learn.distill import DistillConfig
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import TrainConfig

PHASES = ("jump_up", "brachiate", "jump_down")
TINY = ["--num-envs", "4", "--set", "num_steps_per_env=4", "--set", "gradient_length=4",
        "--set", "distill_iterations=1", "--set", "warmup_iterations=1",
        "--set", "ppo_iterations=1", "--set", "ppo.num_mini_batches=2",
        "--set", "ppo.num_learning_epochs=1", "--set", "task_overrides=[terrain_variants=2]"]


@pytest.fixture(scope="module")
def teachers(tmp_path_factory):
    root = tmp_path_factory.mktemp("teachers")
    return {task: train_teacher(TrainConfig(task=task, num_envs=4, iterations=1,
                                            num_steps_per_env=4,
                                            task_overrides=("lidar=false", "terrain_variants=2")),
                                root, progress=False)["run_dir"] for task in PHASES}


def _args(teachers, **swap):
    runs = {**teachers, **swap}
    return [a for p in PHASES for a in ("--teacher", f"{p}={runs[p]}")]


def test_distill_traverse_writes_checkpoints_and_curve(teachers, tmp_path):
    result = CliRunner().invoke(distill, [*_args(teachers), "--out", str(tmp_path), *TINY])
    assert result.exit_code == 0, result.output
    (run,) = tmp_path.iterdir()
    cfg = load_yaml(DistillConfig, run / "config.yaml")
    assert cfg.aux_centerline and cfg.encoder == "ame2" and set(cfg.teachers) == set(PHASES)
    rows = list(csv.DictReader((run / "curve.csv").open()))
    assert [r["stage"] for r in rows] == ["distill", "warmup", "ppo"]
    assert all(float(r["bc"]) >= 0 for r in rows) and float(rows[0]["bc_jump_up"]) >= 0
    assert {"bc_brachiate", "bc_jump_down", "aux", "value", "bc_weight"} <= set(rows[0])
    assert float(rows[2]["bc_weight"]) == 1.0  # linear schedule, first stage-iii update
    for it, stage in enumerate(("distill", "warmup", "ppo")):
        ck = torch.load(run / f"model_{it}.pt", weights_only=False)
        assert ck["stage"] == stage and ck["iter"] == it and ck["config"]["task"] == "traverse"
        assert any(k.startswith("fusion.encoder") for k in ck["student_state_dict"])
    assert "critic_state_dict" in ck
    # train -> distill -> export -> evaluate: the exported student runs in the sim2sim suite.
    export = run / "export"
    assert {p.name for p in export.iterdir()} >= {"policy.onnx", "policy.ts", "metadata.json"}
    from sparsetrav.cli.evaluate_cmd import evaluate

    out = tmp_path / "eval"
    result = CliRunner().invoke(evaluate, [str(export), "--trials", "1", "--out", str(out),
                                           "--no-video", "--part", "traverse",
                                           "--set", "traverse.heights=[1.7]",
                                           "--set", "traverse.episode_s=0.2",
                                           "--set", "terrain_variants=1"])
    assert result.exit_code == 0, result.output
    assert (out / "sim2sim.md").exists() and (out / "sim2sim.json").exists()


def test_missing_teacher_is_a_clear_error(teachers, tmp_path):
    args = [a for a in _args(teachers) if "brachiate" not in a and a != "--teacher"]
    args = [x for a in args for x in ("--teacher", a)]
    result = CliRunner().invoke(distill, [*args, "--out", str(tmp_path), *TINY])
    assert result.exit_code != 0 and "--teacher brachiate=RUN" in result.output


def test_wrong_teacher_for_phase_is_a_clear_error(teachers, tmp_path):
    args = _args(teachers, jump_up=teachers["brachiate"])
    result = CliRunner().invoke(distill, [*args, "--out", str(tmp_path), *TINY])
    assert result.exit_code != 0
    assert "phase 'jump_up'" in result.output and "'brachiate'" in result.output


def test_teacher_width_mismatch_names_phase_and_width(teachers):
    from tensordict import TensorDict

    from sparsetrav.core.learn.distill import TeacherMismatchError, load_teacher

    obs = TensorDict({"proprio": torch.zeros(2, 300), "command": torch.zeros(2, 3),
                      "privileged": torch.zeros(2, 50)}, batch_size=[2])
    with pytest.raises(TeacherMismatchError, match=r"phase 'brachiate'.*width 402"):
        load_teacher(teachers["brachiate"], obs, 23, "brachiate")


def test_encoder_ablation_end_to_end(teachers, tmp_path):
    import json

    from sparsetrav.core.learn.ablation import ENCODER_VARIANTS, ablate_encoders

    base = DistillConfig(task="traverse", teachers=teachers, num_envs=4, num_steps_per_env=4,
                         gradient_length=4, distill_iterations=1,
                         task_overrides=("terrain_variants=2",))
    variants = [ENCODER_VARIANTS[0], ENCODER_VARIANTS[-1]]  # AME-2 + aux, blind
    result = ablate_encoders(base, tmp_path / "runs", tmp_path / "out", eval_steps=6,
                             variants=variants, progress=False)
    saved = json.loads((tmp_path / "out" / "ablation.json").read_text())
    assert saved["env_steps_per_student"] == 1 * 4 * 4
    ame2, blind = saved["variants"]
    assert ame2["encoder_params"] == 13824 and blind["encoder_params"] == 0
    assert set(ame2["bc"]) == {"total", *PHASES}
    assert ame2["centerline_probe"] >= 0 and ame2["centerline_head"] >= 0
    assert blind["centerline_head"] is None
    assert (tmp_path / "out" / "ablation.png").stat().st_size > 1000
    assert "AME-2 (PC) + aux" in (tmp_path / "out" / "ablation.md").read_text()
    assert len(result["variants"]) == 2
