"""The torch device the env runtime runs its task, sensor and actuation code on.

Tasks, sensors and the actuation pipeline allocate their buffers the way
dm_control-style code does, ``torch.zeros(env.num_envs, ...)`` with no
``device=``. Rather than asking every task (plugins included) to thread a
device through, the env runs construction, reset and step inside torch's
default-device context (``with torch.device(env.device):``), so those
allocations land on the backend's device and the task code stays unchanged.

torch implements that context as a ``TorchFunctionMode``, which sees every
torch call made inside it: on the reference machine it adds ~9 µs to a small
CPU op (7 -> 16 µs, see ``docs/warp_backend.md``). So the scope is entered only
when the default device differs from the env's: a CPU run (the default device
is already ``cpu``) pays nothing; a GPU run pays it once per torch call, small
next to a CUDA launch.
"""

from __future__ import annotations

import contextlib

import torch


def same_device(a: torch.device, b: torch.device) -> bool:
    """Whether ``a`` and ``b`` name one device (``cuda`` without an index = any cuda)."""
    if a.type != b.type:
        return False
    return a.index is None or b.index is None or a.index == b.index


def device_scope(device: str | torch.device) -> contextlib.AbstractContextManager:
    """A context in which torch factory calls without ``device=`` allocate on ``device``."""
    device = torch.device(device)
    if same_device(torch.get_default_device(), device):
        return contextlib.nullcontext()
    return device  # a torch.device is itself the default-device context manager
