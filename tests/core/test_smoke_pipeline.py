"""The smoke-scale pipeline (what `make demo` runs) writes every stage's artefacts."""

from __future__ import annotations

import json
import pathlib

from sparsetrav.cli.distill_cmd import export_student_of_run
from sparsetrav.core.pipeline import SmokePipelineConfig, run_smoke_pipeline


def test_pipeline_runs_every_stage_and_reports(tmp_path):
    cfg = SmokePipelineConfig(out=tmp_path, teacher_envs=4, teacher_iterations=1,
                              distill_envs=4, distill_iterations=1, warmup_iterations=1,
                              ppo_iterations=1, steps_per_iteration=4, terrain_variants=1,
                              eval_trials=1, eval_episode_s=0.2, video=False,
                              students=("traverse", "ducking"))
    said = []
    summary = run_smoke_pipeline(cfg, export_student_of_run, say=said.append, progress=False)
    names = [s["stage"] for s in summary["stages"]]
    assert names == ["train teacher jump_up", "train teacher brachiate",
                     "train teacher jump_down", "train teacher ducking",
                     "distill + export student traverse", "distill + export student ducking",
                     "evaluate sim2sim traverse", "evaluate sim2sim ducking"]
    for task in ("traverse", "ducking"):
        export = summary["students"][task]["export"]
        assert (tmp_path / "runs").as_posix() in export
        assert {"policy.onnx", "metadata.json"} <= {p.name for p in
                                                    pathlib.Path(export).iterdir()}
    assert len(summary["evaluation"]["traverse"]["traverse"]) == 1
    assert len(summary["evaluation"]["ducking"]["ducking"]) == 1
    md = (tmp_path / "pipeline.md").read_text()
    assert "SMOKE SCALE" in md and "sim2sim table" in md
    assert json.loads((tmp_path / "pipeline.json").read_text())["scale"] == "smoke"
    assert any("evaluate sim2sim ducking" in s for s in said)
