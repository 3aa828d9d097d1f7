"""Shrink a teacher checkpoint for committing: Adam's moments stored as bfloat16, and the
resume state beside it compressed.

``python -m sparsetrav.core.learn.slim SRC.pt DST.pt``. The optimizer state is
two thirds of an rsl-rl checkpoint (two moments per weight); halving it keeps a
256-unit teacher with a privileged height map under the 5 MB the repository
allows per checkpoint. The weights and normalizers stay float32, so the policy
is unchanged; on resume ``torch.optim.Optimizer.load_state_dict`` casts the
moments back to the parameters' dtype (a rounding of ~0.4 % relative in the
moments, which only the next few steps' effective rates feel).

When ``SRC``'s resume state ``state_<it>.pt`` is beside it, ``DST``'s folder gets it
xz-compressed as ``state_<it>.pt.xz`` (a 256-env state: 7.3 MB -> 3.0 MB), which
``sparsetrav train --resume`` reads: the next session goes on with the run's own
episodes, curriculum levels and per-env assist scales instead of fresh episodes at
the config's initial level (``--no-state`` leaves it out).
"""

from __future__ import annotations

import argparse
import pathlib

import torch

from sparsetrav.core.checkpoints import save_compressed
from sparsetrav.core.learn.curve_runner import resume_state_path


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


def compress_state(src: pathlib.Path | str, dst: pathlib.Path | str) -> pathlib.Path | None:
    """Write the resume state of checkpoint ``src`` beside checkpoint ``dst`` as
    ``state_<it>.pt.xz``; the path written, or None when ``src`` has no state file."""
    state = resume_state_path(pathlib.Path(src))
    if not state.exists():
        return None
    target = resume_state_path(pathlib.Path(dst))
    target = target.with_name(target.name + ".xz")
    target.parent.mkdir(parents=True, exist_ok=True)
    save_compressed(torch.load(state, map_location="cpu", weights_only=False), target)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("src", type=pathlib.Path)
    parser.add_argument("dst", type=pathlib.Path)
    parser.add_argument("--no-state", action="store_true",
                        help="leave the resume state out (a weights-only copy)")
    args = parser.parse_args()
    before, after = slim_checkpoint(args.src, args.dst)
    print(f"{args.dst}: {before / 1e6:.2f} MB -> {after / 1e6:.2f} MB")
    state = None if args.no_state else compress_state(args.src, args.dst)
    if state is not None:
        raw = resume_state_path(args.src).stat().st_size
        print(f"{state}: {raw / 1e6:.2f} MB -> {state.stat().st_size / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
