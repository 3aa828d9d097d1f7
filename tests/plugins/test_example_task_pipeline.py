"""The example plugin's task trains, distills, exports and evaluates through core alone.

Nothing in core names ``stone_walk``: its success rule, distillation recipe and suite
part come from its TaskSpec (``sparsetrav_example_task.stone_walk_contract``).
"""

from __future__ import annotations

from sparsetrav_example_task.stone_walk_contract import STONE_WALK_SUCCESS

from sparsetrav.cli.distill_cmd import export_student_of_run
from sparsetrav.core.evaluate.levels import LevelsConfig, run_levels
from sparsetrav.core.pipeline import SmokePipelineConfig, run_smoke_pipeline


def test_example_task_trains_distills_and_evaluates_with_no_core_edit(tmp_path):
    cfg = SmokePipelineConfig(out=tmp_path, teacher_envs=4, teacher_iterations=1,
                              distill_envs=4, distill_iterations=1, warmup_iterations=0,
                              ppo_iterations=0, steps_per_iteration=4, terrain_variants=1,
                              eval_trials=2, eval_episode_s=0.2, video=False,
                              students=("stone_walk",))
    summary = run_smoke_pipeline(cfg, export_student_of_run, say=lambda _m: None,
                                 progress=False)
    assert [s["stage"] for s in summary["stages"]] == [
        "train teacher stone_walk", "distill + export student stone_walk",
        "evaluate sim2sim stones"]
    (row,) = summary["evaluation"]["stone_walk"]["stones"]
    assert row["goal_ahead"] == 1.0 and row["trials"] == 2 and len(row["per_trial"]) == 2
    assert row["steps"] == 10  # 0.2 s episodes at 50 Hz: every trial timed out
    table = (tmp_path / "eval" / "stones" / "sim2sim.md").read_text()
    assert "## Stone walk (success rate [%])" in table and "| 1.00 | 0 |" in table

    levels = run_levels(summary["teachers"]["stone_walk"],
                        LevelsConfig(levels=(0.0,), episodes=2, validation=False,
                                     overrides=("task.episode_length_s=0.2",)),
                        tmp_path / "levels")
    assert levels["success"] == STONE_WALK_SUCCESS.description
    (level,) = levels["levels"]
    assert level["episodes"] == 2 and level["terminations"]["time_out"] == 2
