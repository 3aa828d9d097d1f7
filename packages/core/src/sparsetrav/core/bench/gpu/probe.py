"""Stage ``probe``: what the machine has, and the first steps of the env on the device.

The first steps compile (or load from ``WARP_CACHE_PATH``) every mujoco_warp kernel
the task's model needs, so their time is the cold-compile cost the later stages
no longer pay. On CUDA the env is first built with CUDA graphs; if capturing
fails, the error is kept and the stage tries again without them, and the
orchestrator runs the later stages with what worked.
"""

from __future__ import annotations

import importlib.metadata as md
import platform
import sys
import time

import torch

from sparsetrav.core.bench.gpu.envs import build_env, checkpoint_config, on_device
from sparsetrav.core.bench.gpu.record import Clock, Record, gpu_memory

PACKAGES = ("torch", "warp-lang", "mujoco", "mujoco-warp", "rsl-rl-lib", "tensordict", "numpy",
            "scipy", "onnxruntime", "sparsetrav-core")
FIRST_STEPS = 3


def versions() -> dict:
    found = {}
    for name in PACKAGES:
        try:
            found[name] = md.version(name)
        except md.PackageNotFoundError:
            found[name] = None
    return found


def machine(device: torch.device) -> dict:
    info = {"python": sys.version.split()[0], "platform": platform.platform(),
            "torch_cuda": torch.version.cuda, "cuda_available": torch.cuda.is_available(),
            "versions": versions()}
    if device.type == "cuda":
        props = torch.cuda.get_device_properties(device)
        info.update(gpu=props.name, gpu_capability=f"{props.major}.{props.minor}",
                    gpu_multiprocessors=props.multi_processor_count,
                    gpu_memory_gib=round(props.total_memory / 2**30, 1))
    return info


def first_steps(cfg, num_envs: int) -> dict:
    start = time.perf_counter()
    env = build_env(cfg)
    built = time.perf_counter() - start
    actions = torch.zeros(num_envs, env.num_actions, device=env.device)
    clock = Clock(env.device)
    with torch.inference_mode():
        env.step(actions)
        first = clock.seconds()
        for _ in range(FIRST_STEPS - 1):
            env.step(actions)
    return {"build_s": round(built, 2), "first_step_s": round(first, 2),
            "steps_s": round(clock.seconds(), 2), "memory": gpu_memory(env.device)}


def run(params: dict, rec: Record) -> None:
    device = torch.device(params["device"])
    rec.update(**machine(device))
    import warp

    warp.init()
    rec.update(warp_devices=[str(d) for d in warp.get_devices()])
    base = checkpoint_config(params["checkpoint"])
    tries = [True, False] if device.type == "cuda" else [False]
    for graph in tries:
        cfg = on_device(base, params["device"], graph, params["num_envs"],
                        tuple(params.get("task_overrides", ())))
        try:
            rec.update(first_steps=first_steps(cfg, params["num_envs"]), cuda_graph=graph)
            return
        except Exception as exc:  # capture or compile failure: say so, try without graphs
            rec.update(**{f"error_cuda_graph_{str(graph).lower()}":
                          f"{type(exc).__name__}: {exc}"[:2000]})
    raise RuntimeError("the env did not step on the device with or without CUDA graphs")
