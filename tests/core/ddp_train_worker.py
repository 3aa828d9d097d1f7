"""One rank of a torchrun-launched teacher run on the CPU (gloo), for test_train_distributed.

Usage (what the test runs):
    python -m torch.distributed.run --standalone --nproc_per_node=2 ddp_train_worker.py RUNS OUT

Trains a tiny ducking teacher through ``train_teacher`` and writes, per rank,
``OUT/rank<R>.json``: the summary, a checksum of the first observations (ranks
must differ: seed + rank) and of the policy and critic weights before and
after learning (ranks must agree: rank 0's weights are broadcast and gradients
all-reduced every update).
"""

from __future__ import annotations

import json
import pathlib
import sys
from typing import ClassVar

import torch

import sparsetrav.core.learn.teacher as teacher
from sparsetrav.core.learn.train_config import TrainConfig


def _checksum(module_list) -> float:
    return float(sum(p.detach().double().sum() for m in module_list for p in m.parameters()))


class RecordingRunner(teacher.DistributedCurveRunner):
    """The runner train_teacher builds, recording what the test compares."""

    record: ClassVar[dict] = {}

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        obs = self.env.get_observations()
        RecordingRunner.record["obs"] = float(obs["privileged"].double().sum())
        models = (self.alg.actor, self.alg.critic)
        RecordingRunner.record["weights_before"] = _checksum(models)
        super().learn(num_learning_iterations, init_at_random_ep_len)
        RecordingRunner.record["weights_after"] = _checksum(models)


def main() -> None:
    runs, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    torch.set_num_threads(1)  # two ranks share the test machine's cores
    teacher.DistributedCurveRunner = RecordingRunner  # the name _train looks up
    cfg = TrainConfig.smoke(task="ducking", num_envs=2, iterations=2, seed=7,
                            task_overrides=("lidar=false", "terrain_variants=2"),
                            env_overrides=("sim.nthread=1",))
    summary = teacher.train_teacher(cfg, runs, progress=False)
    rank = summary["rank"]
    record = {**RecordingRunner.record, "summary": summary}
    (out / f"rank{rank}.json").write_text(json.dumps(record, default=str))


if __name__ == "__main__":
    main()
