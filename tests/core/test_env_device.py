"""The env runtime puts every tensor on ``env.device``, with the task code unchanged.

There is no GPU here, so the test makes the device *differ from torch's default*
the other way round: the process default is ``meta`` (tensors without data),
the env's is ``cpu``. Any buffer a task, sensor, reward or the runtime
allocates without ``device=`` outside the env's device scope becomes a meta
tensor, which either raises when mixed with the physics rows or shows up in
the checks below. That is the same defect a ``cuda:0`` run would hit.
"""

from __future__ import annotations

import contextlib

import pytest
import torch
from tensordict import TensorDict

from sparsetrav.core.env import EnvConfig, SparsetravEnv
from sparsetrav.core.env.snapshot import snapshot_env
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sim import SimConfig
from sparsetrav.core.sim.device import device_scope

CPU = torch.device("cpu")
HOOKS = ("setup", "reset", "pre_physics", "post_physics", "failures", "privileged", "command",
         "success", "phase")


def _tensors(tree, path=""):
    """(path, tensor) for every tensor in nested dicts/lists/TensorDicts."""
    if isinstance(tree, torch.Tensor):
        yield path, tree
    elif isinstance(tree, TensorDict | dict):
        for key, value in tree.items():
            yield from _tensors(value, f"{path}.{key}")
    elif isinstance(tree, list | tuple):
        for i, value in enumerate(tree):
            yield from _tensors(value, f"{path}[{i}]")


def _off_device(tree, device):
    return [f"{p} on {t.device}" for p, t in _tensors(tree) if t.device != device]


def _record_default_device(task, seen: dict) -> None:
    """Wrap the task's hooks (on the instance) to record torch's default device in them."""
    for name in HOOKS:
        original = getattr(task, name)

        def hook(*args, _original=original, _name=name, **kwargs):
            seen.setdefault(_name, set()).add(torch.get_default_device())
            return _original(*args, **kwargs)
        setattr(task, name, hook)


# ducking (height map, overhead bars) and brachiate (hanging starts settled at
# setup, ladder contacts); the other ladder tasks share brachiate's machinery
# and the warp parity test runs all five. The warp case (marked `warp`: `make test`
# runs it, a plain `pytest` does not) checks the backend's own buffers and mirrors too.
@pytest.mark.parametrize(("task_name", "backend"), [
    ("ducking", "cpu"), ("brachiate", "cpu"),
    pytest.param("ducking", "warp", marks=pytest.mark.warp)])
def test_every_env_tensor_lives_on_env_device(task_name, backend):
    if backend == "warp":
        # ImportError too: installed but no working warp-lang build for this platform.
        pytest.importorskip("mujoco_warp", exc_type=ImportError, reason="mujoco-warp unavailable "
                            "(optional: pip install -e 'packages/core[warp]')")
    spec = get_registry().get("task", task_name)
    # Episodes of 3 control steps: the 4-step rollout goes through an auto-reset.
    task = spec.factory(spec.config(terrain_variants=2, episode_length_s=0.06))
    seen: dict[str, set] = {}
    _record_default_device(task, seen)
    sim = SimConfig(backend=backend)
    with torch.device("meta"):
        env = SparsetravEnv(task, EnvConfig(num_envs=2, seed=1, sim=sim))
        assert env.device == CPU
        outputs = []
        for _ in range(4):
            actions = 0.1 * torch.ones(2, env.num_actions, device=CPU)
            outputs.append(env.step(actions))
    assert any(out[2].all() for out in outputs), "no auto-reset: episode_length_s not honoured"
    obs, reward, done, extras = outputs[-1]
    problems = _off_device({"obs": obs, "reward": reward, "done": done, "extras": extras}, CPU)
    # Every buffer the env, task, sensors and curriculum hold (the resume snapshot's
    # walk) and the backend's own rows.
    problems += _off_device(snapshot_env(env), CPU)
    assert not problems, f"tensors not on env.device: {problems[:8]}"
    assert obs["proprio"].isfinite().all() and reward.isfinite().all()
    assert set(seen) == set(HOOKS), f"hooks never called: {set(HOOKS) - set(seen)}"
    wrong = {name: devs for name, devs in seen.items() if devs != {CPU}}
    assert not wrong, f"task hooks ran outside the env's device scope: {wrong}"


def test_device_scope_is_skipped_when_the_default_already_matches():
    # torch's default-device context intercepts every torch call; a CPU run must not
    # pay for it (docs/warp_backend.md measures the cost).
    assert isinstance(device_scope("cpu"), contextlib.nullcontext)
    with torch.device("meta"):
        scope = device_scope("cpu")
        assert not isinstance(scope, contextlib.nullcontext)
        with scope:
            assert torch.zeros(1).device == CPU
        assert torch.zeros(1).device.type == "meta"
