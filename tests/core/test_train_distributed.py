"""Multi-process teacher training (torchrun, gloo on the CPU) and the per-rank settings.

rsl-rl's own distributed setup is NCCL on ``cuda:LOCAL_RANK``; on the CPU
:class:`DistributedCurveRunner` does the same with gloo, so this test runs the
real path (parameter broadcast, gradient/KL/normalizer all-reduce, rank-0-only
writes, per-rank seeds) on a machine without GPUs.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest
import torch

from sparsetrav.core.learn.distributed import RankInfo, rank_config
from sparsetrav.core.learn.train_config import TrainConfig

WORKER = pathlib.Path(__file__).with_name("ddp_train_worker.py")


def test_rank_info_reads_torchrun_variables_and_names_bad_ones():
    assert RankInfo.from_environ({}) == RankInfo(rank=0, local_rank=0, world_size=1)
    info = RankInfo.from_environ({"WORLD_SIZE": "4", "RANK": "3", "LOCAL_RANK": "1"})
    assert (info.rank, info.local_rank, info.world_size, info.is_main) == (3, 1, 4, False)
    with pytest.raises(ValueError, match="LOCAL_RANK='x'"):
        RankInfo.from_environ({"WORLD_SIZE": "2", "LOCAL_RANK": "x"})
    with pytest.raises(ValueError, match="RANK=2"):
        RankInfo.from_environ({"WORLD_SIZE": "2", "RANK": "2"})


def test_rank_config_gives_each_rank_its_seed_and_gpu():
    cfg = TrainConfig(seed=10, env_overrides=("sim.backend=warp", "sim.device=cuda:0"))
    assert rank_config(cfg, RankInfo()) is cfg  # one process: untouched
    rank3 = rank_config(cfg, RankInfo(rank=3, local_rank=1, world_size=4))
    assert rank3.seed == 13
    assert rank3.env_overrides == ("sim.backend=warp", "sim.device=cuda:1")
    cpu = rank_config(TrainConfig(seed=0), RankInfo(rank=1, local_rank=1, world_size=2))
    assert cpu.seed == 1 and cpu.env_overrides == ("sim.device=cpu",)
    with pytest.raises(ValueError, match=r"sim\.device=meta"):
        rank_config(TrainConfig(env_overrides=("sim.device=meta",)),
                    RankInfo(rank=0, world_size=2))


@pytest.mark.slow
def test_two_ranks_train_in_sync_and_only_rank_0_writes(tmp_path):
    runs, out = tmp_path / "runs", tmp_path / "out"
    out.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("WORLD_SIZE", "RANK", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT")}
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
           str(WORKER), str(runs), str(out)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    ranks = [json.loads((out / f"rank{r}.json").read_text()) for r in (0, 1)]
    assert [r["summary"]["seed"] for r in ranks] == [7, 8]
    assert [r["summary"]["device"] for r in ranks] == ["cpu", "cpu"]
    # Per-rank seeds: the ranks' envs start from different random states.
    assert ranks[0]["obs"] != ranks[1]["obs"]
    assert ranks[0]["weights_before"] != ranks[1]["weights_before"]  # seeded init differs
    # rsl-rl broadcast rank 0's weights at the start and all-reduced every update: the
    # replicas end identical (a rank training alone would drift from the others).
    after = [r["weights_after"] for r in ranks]
    assert after[0] == pytest.approx(after[1], rel=1e-9, abs=1e-9)
    assert after[0] != pytest.approx(ranks[0]["weights_before"], abs=1e-6)
    # Only rank 0 wrote: one run folder, with the base seed in its config.
    folders = list(runs.iterdir())
    assert len(folders) == 1, folders
    run = folders[0]
    assert ranks[0]["summary"]["run_dir"] == str(run) and ranks[1]["summary"]["run_dir"] is None
    assert "seed: 7" in (run / "config.yaml").read_text()
    assert (run / "model_1.pt").exists() and (run / "curve.csv").exists()
    assert torch.load(run / "model_1.pt", weights_only=False)["iter"] == 1
