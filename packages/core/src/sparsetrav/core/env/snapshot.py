"""Exact snapshots of a running env, so a killed training run resumes bit for bit.

What the next step depends on is spread over many small objects: the backend's
physics rows, the actuation pipeline (battery charge, winding temperatures,
filter state), the task's episode bookkeeping, sensors between refreshes, the
curriculum, the reward sums, and the random generators. Rather than asking
every task and sensor (plugins included) to write its own ``state_dict``, the
snapshot walks the env's object graph once and records every mutable leaf it
finds on the project's own objects: tensors, numpy arrays, Python scalars,
random generators and TensorDicts. Restoring writes tensors back *in place*,
because several objects share one tensor (views of the backend's rows, a
pipeline buffer read by a reward term) and replacing the object would split
them.

Walked: attributes of objects whose class lives in a ``sparsetrav`` module
(frozen dataclasses — configs — are skipped: they never change), and the dicts,
lists, tuples and namespaces they hold. Not walked: the backend (it has its own
:meth:`~sparsetrav.core.sim.SimBackend.state_dict`), MuJoCo objects, the
plugin registry, the attributes in :data:`SKIP_ATTRS` (derived constants such as
``ids``: entries a state file holds under them are ignored on restore), and
anything from other libraries.
"""

from __future__ import annotations

import dataclasses
import types
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict

SCALARS = (bool, int, float, complex, str, type(None))
LEAVES = (torch.Tensor, np.ndarray, torch.Generator, np.random.Generator, TensorDict)
#: attributes never walked: the plugin registry, the robot, the model and the backend, the
#: configs, and constants derived from the model (``ids``: body and joint index sets;
#: ``observation_layout``: each group's term widths; ``mirror``: the left/right index maps,
#: built on first use, so a run that switches symmetry on at a resume has one the file
#: lacks), which a state file need not hold
SKIP_ATTRS = frozenset({"registry", "robot", "model", "backend", "cfg", "env_cfg", "ids",
                        "observation_layout", "mirror"})


def _walkable(obj: Any) -> bool:
    cls = type(obj)
    if not cls.__module__.startswith("sparsetrav"):
        return False
    return not (dataclasses.is_dataclass(obj) and cls.__dataclass_params__.frozen)


def _children(obj: Any) -> list[tuple[str, Any]]:
    if isinstance(obj, dict):
        return [(repr(k), v) for k, v in obj.items()]
    if isinstance(obj, list | tuple):
        return [(f"[{i}]", v) for i, v in enumerate(obj)]
    if isinstance(obj, types.SimpleNamespace) or _walkable(obj):
        return [(k, v) for k, v in vars(obj).items() if k not in SKIP_ATTRS]
    return []


def _leaves(root: Any, skip: tuple[Any, ...]) -> dict[str, tuple[Any, str, Any]]:
    """path → (owner, key, value) for every snapshot leaf reachable from ``root``."""
    seen = {id(s) for s in skip}
    out: dict[str, tuple[Any, str, Any]] = {}
    stack: list[tuple[str, Any]] = [("", root)]
    while stack:
        path, obj = stack.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        for key, value in _children(obj):
            sub = f"{path}.{key}" if path else key
            if isinstance(value, LEAVES) or (isinstance(value, SCALARS)
                                             and not isinstance(obj, tuple)):
                out[sub] = (obj, key, value)
            else:
                stack.append((sub, value))
    return out


def _skipped(path: str) -> bool:
    """Whether the entry ``path`` lies under an attribute in :data:`SKIP_ATTRS`."""
    return any(part in SKIP_ATTRS for part in path.split("."))


def _copy(value: Any) -> Any:
    if isinstance(value, torch.Tensor | TensorDict):
        return value.clone()
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, torch.Generator):
        return {"torch_generator": value.get_state()}
    if isinstance(value, np.random.Generator):
        return {"numpy_generator": value.bit_generator.state}
    return value


def _assign(owner: Any, key: str, value: Any) -> None:
    if isinstance(owner, dict):
        owner[next(k for k in owner if repr(k) == key)] = value
    elif isinstance(owner, list):
        owner[int(key[1:-1])] = value
    else:
        setattr(owner, key, value)


def _restore(path: str, owner: Any, key: str, current: Any, saved: Any) -> None:
    if isinstance(current, torch.Generator):
        current.set_state(saved["torch_generator"])
    elif isinstance(current, np.random.Generator):
        current.bit_generator.state = saved["numpy_generator"]
    elif isinstance(current, torch.Tensor) and isinstance(saved, torch.Tensor) \
            and current.shape == saved.shape and current.dtype == saved.dtype:
        current.copy_(saved)  # in place: other objects may hold this tensor
    elif isinstance(current, np.ndarray) and isinstance(saved, np.ndarray) \
            and current.shape == saved.shape and current.flags.writeable:
        current[...] = saved
    elif isinstance(owner, tuple):
        raise ValueError(f"snapshot entry {path!r} sits in a tuple and changed shape; "
                         "it cannot be restored in place")
    else:
        _assign(owner, key, _copy(saved))


def snapshot_env(env: Any) -> dict[str, Any]:
    """A deep copy of everything ``env`` needs to continue exactly where it is."""
    leaves = _leaves(env, skip=(env.backend,))
    return {"backend": env.backend.state_dict(),
            "objects": {path: _copy(value) for path, (_, _, value) in leaves.items()}}


def restore_env(env: Any, snapshot: dict[str, Any]) -> None:
    """Put ``env`` (built with the same config) back into the state of ``snapshot``.

    Raises ``ValueError`` naming the entries that do not match (another task,
    config or project version built the env) rather than restoring half of it;
    an entry that is ``None`` on the side that has it (an optional field left
    unset) is no mismatch.
    """
    env.backend.load_state_dict(snapshot["backend"])
    leaves = _leaves(env, skip=(env.backend,))
    # Entries under a skipped attribute (a state file written while ``ids`` was walked)
    # are constants of the build, not state: nothing to restore.
    saved = {k: v for k, v in snapshot["objects"].items() if not _skipped(k)}
    # An entry that is None on one side only is an optional field one version has and
    # the other lacks, unset (e.g. a per-env state its setting leaves off): there is
    # nothing to restore, so a state file written before (or after) it still fits.
    missing = sorted(k for k in set(saved) - set(leaves) if saved[k] is not None)
    extra = sorted(k for k in set(leaves) - set(saved) if leaves[k][2] is not None)
    if missing or extra:
        raise ValueError(
            "env snapshot does not fit this env (built from another config or version): "
            f"saved but not here {missing[:5]}, here but not saved {extra[:5]}")
    for path, (owner, key, current) in leaves.items():
        if path in saved:
            _restore(path, owner, key, current, saved[path])
