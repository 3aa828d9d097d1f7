"""Multi-GPU teacher training: one process per GPU, rsl-rl's torch.distributed path.

Launched with torchrun, which sets ``WORLD_SIZE``, ``RANK`` and ``LOCAL_RANK``
for every process (one per GPU)::

    torchrun --nproc_per_node=4 --no-python sparsetrav train brachiate --num-envs 4096 \\
        --set env.sim.backend=warp --set env.sim.device=cuda:0

Each rank simulates its own ``num_envs`` envs on ``cuda:LOCAL_RANK`` (the
``sim.device`` given names the device type; the index is the rank's) with seed
``seed + RANK``, so ranks collect different experience. rsl-rl broadcasts rank
0's weights at the start and all-reduces gradients, KL and normalizer statistics
each update. Only rank 0 writes the run folder (config, checkpoints, curve,
TensorBoard); the other ranks' loggers write nothing (rsl-rl) and their curve
rows go to a scratch folder that is deleted at the end.

rsl-rl 5.5 initializes only NCCL and insists on ``device == cuda:LOCAL_RANK``.
:class:`DistributedCurveRunner` keeps that path for CUDA devices and does the same
bookkeeping with the gloo backend when the device is the CPU, so the whole
distributed path (broadcast, all-reduce, rank-0-only writes, per-rank seeds)
runs in the test suite on a machine without GPUs.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping

import torch

from sparsetrav.core.learn.curve_runner import CurveRunner
from sparsetrav.core.learn.train_config import TrainConfig


@dataclasses.dataclass(frozen=True)
class RankInfo:
    """This process's place in a torchrun launch (``world_size == 1``: a single process)."""

    rank: int = 0
    local_rank: int = 0
    world_size: int = 1

    @property
    def distributed(self) -> bool:
        return self.world_size > 1

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    @classmethod
    def from_environ(cls, environ: Mapping[str, str] | None = None) -> RankInfo:
        """Read torchrun's ``WORLD_SIZE``/``RANK``/``LOCAL_RANK`` (absent: one process)."""
        environ = os.environ if environ is None else environ
        values = {}
        for var, default in (("WORLD_SIZE", "1"), ("RANK", "0"), ("LOCAL_RANK", "0")):
            text = environ.get(var, default)
            try:
                values[var] = int(text)
            except ValueError:
                raise ValueError(f"{var}={text!r}: not an integer; launch with torchrun, which "
                                 "sets WORLD_SIZE, RANK and LOCAL_RANK") from None
        world, rank, local = values["WORLD_SIZE"], values["RANK"], values["LOCAL_RANK"]
        if world < 1 or not (0 <= rank < world) or not (0 <= local < world):
            raise ValueError(f"WORLD_SIZE={world}, RANK={rank}, LOCAL_RANK={local}: need "
                             "0 <= RANK, LOCAL_RANK < WORLD_SIZE; launch with torchrun")
        return cls(rank=rank, local_rank=local, world_size=world)


def _device_override(overrides: tuple[str, ...]) -> str:
    """The ``sim.device`` the env overrides set (the last one wins), or EnvConfig's default."""
    device = "cpu"
    for text in overrides:
        key, _, value = text.partition("=")
        if key.strip() == "sim.device":
            device = value.strip()
    return device


def rank_config(cfg: TrainConfig, info: RankInfo) -> TrainConfig:
    """``cfg`` for this rank: seed ``seed + rank``; a CUDA ``sim.device`` -> ``cuda:LOCAL_RANK``.

    A single process gets ``cfg`` back unchanged. A CPU device stays the CPU (gloo
    ranks: tests and CI); rsl-rl's NCCL path needs one GPU per rank.
    """
    if not info.distributed:
        return cfg
    device = torch.device(_device_override(cfg.env_overrides))
    overrides = tuple(o for o in cfg.env_overrides if o.partition("=")[0].strip() != "sim.device")
    if device.type == "cuda":
        device = torch.device("cuda", info.local_rank)
    elif device.type != "cpu":
        raise ValueError(f"env_overrides sim.device={device}: distributed training runs on "
                         "cuda (one GPU per rank, NCCL) or cpu (gloo); use sim.device=cuda:0")
    return dataclasses.replace(cfg, seed=cfg.seed + info.rank,
                               env_overrides=(*overrides, f"sim.device={device}"))


class DistributedCurveRunner(CurveRunner):
    """A :class:`CurveRunner` whose distributed setup also works on the CPU (gloo)."""

    def _configure_multi_gpu(self) -> None:
        if torch.device(self.device).type == "cuda":
            super()._configure_multi_gpu()  # rsl-rl's own: NCCL, device must be cuda:LOCAL_RANK
            return
        # The attributes rsl-rl's setup leaves (its PPO and Logger read them), with gloo.
        info = RankInfo.from_environ()
        self.gpu_world_size, self.is_distributed = info.world_size, info.distributed
        self.gpu_local_rank, self.gpu_global_rank = info.local_rank, info.rank
        if not info.distributed:
            self.cfg["multi_gpu"] = None
            return
        self.cfg["multi_gpu"] = {"global_rank": info.rank, "local_rank": info.local_rank,
                                 "world_size": info.world_size}
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=info.rank,
                                                 world_size=info.world_size)


def finish(info: RankInfo) -> None:
    """Leave the process group (a clean exit; torch warns about one left open)."""
    if info.distributed and torch.distributed.is_initialized():
        torch.distributed.destroy_process_group()
