"""A stage's figures as a JSON file rewritten on every update, and device helpers."""

from __future__ import annotations

import json
import math
import os
import pathlib
import time

import torch


def write_json(path: pathlib.Path, data: dict) -> None:
    """Write atomically: a reader (or a kill) never sees half a file."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=1, default=_plain, allow_nan=False) + "\n")
    os.replace(tmp, path)


def _plain(value):
    if isinstance(value, torch.Tensor):
        return value.tolist()
    if isinstance(value, pathlib.Path):
        return str(value)
    return repr(value)


def finite(value: float | None) -> float | None:
    """JSON has no NaN: a missing figure is null."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


class Record:
    """A stage's figures, on disk after every :meth:`update`."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path, self.data = pathlib.Path(path), {}

    def update(self, **fields) -> None:
        self.data.update(fields)
        write_json(self.path, self.data)


def sync(device: torch.device) -> None:
    """Wait for the device's queued work, so a host clock times it."""
    if device.type == "cuda":
        torch.cuda.synchronize(device)


class Clock:
    """Seconds since creation, after syncing ``device``."""

    def __init__(self, device: torch.device) -> None:
        self.device = device
        sync(device)
        self.start = time.perf_counter()

    def seconds(self) -> float:
        sync(self.device)
        return time.perf_counter() - self.start


def gpu_memory(device: torch.device) -> dict | None:
    """Device-wide memory in use (torch's and warp's allocations alike), GiB."""
    if device.type != "cuda":
        return None
    free, total = torch.cuda.mem_get_info(device)
    return {"used_gib": round((total - free) / 2**30, 2), "total_gib": round(total / 2**30, 2),
            "torch_peak_gib": round(torch.cuda.max_memory_allocated(device) / 2**30, 2)}
