"""Shrink a teacher checkpoint for committing: Adam's moments stored as bfloat16.

``python -m sparsetrav.core.learn.slim SRC.pt DST.pt``. The optimizer state is
two thirds of an rsl-rl checkpoint (two moments per weight); halving it keeps a
256-unit teacher with a privileged height map under the 5 MB the repository
allows per checkpoint. The weights and normalizers stay float32, so the policy
is unchanged; on resume ``torch.optim.Optimizer.load_state_dict`` casts the
moments back to the parameters' dtype (a rounding of ~0.4 % relative in the
moments, which only the next few steps' effective rates feel).
"""

from __future__ import annotations

import argparse
import pathlib

import torch


def slim_checkpoint(src: pathlib.Path | str, dst: pathlib.Path | str) -> tuple[int, int]:
    """Write ``src`` to ``dst`` with float32 optimizer moments as bfloat16; (bytes before,
    bytes after)."""
    src, dst = pathlib.Path(src), pathlib.Path(dst)
    ckpt = torch.load(src, map_location="cpu", weights_only=False)
    if "optimizer_state_dict" not in ckpt:
        raise ValueError(f"{src}: no optimizer_state_dict; expected an rsl-rl checkpoint "
                         "(model_<it>.pt of a sparsetrav train run)")
    for state in ckpt["optimizer_state_dict"]["state"].values():
        for key, value in state.items():
            if key != "step" and torch.is_tensor(value) and value.dtype == torch.float32:
                state[key] = value.to(torch.bfloat16)
    dst.parent.mkdir(parents=True, exist_ok=True)
    torch.save(ckpt, dst)
    return src.stat().st_size, dst.stat().st_size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src", type=pathlib.Path)
    parser.add_argument("dst", type=pathlib.Path)
    args = parser.parse_args()
    before, after = slim_checkpoint(args.src, args.dst)
    print(f"{args.dst}: {before / 1e6:.2f} MB -> {after / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
