"""An exported *untrained* student: the deploy stack's dry-run policy.

The deploy tests and benchmarks, and a user bringing up a robot connection
before any training, need a real exported policy (same ONNX/TorchScript
graph, metadata and observation layout as a trained one) whose weights do not
matter. It is built from the traverse env's metadata with a seeded init.
"""

from __future__ import annotations

import pathlib

import torch


def export_untrained_student(out_dir: pathlib.Path | str, seed: int = 0,
                             torchscript: bool = True) -> pathlib.Path:
    """Write policy.onnx (+ policy.ts) and metadata.json of a seeded, untrained traverse
    student to ``out_dir`` and return it."""
    from sparsetrav.core.env.factory import make_env
    from sparsetrav.perception.export.student import export_student
    from sparsetrav.perception.student import PerceptiveStudent, StudentConfig

    torch.manual_seed(seed)
    env = make_env("traverse", 1, ["task.terrain_variants=1", "task.terrain_levels=1",
                                   "env.sim.nthread=1"])
    cfg = StudentConfig()
    student = PerceptiveStudent(cfg.obs.dummy_observations(8), cfg.obs_groups(), "student",
                                cfg.obs.num_actions, **cfg.model_kwargs()).eval()
    out = pathlib.Path(out_dir)
    export_student(student, env, out, torchscript=torchscript)
    return out
