"""Stage ``throughput`` (one env count per process): env-steps/s stepping alone and with PPO.

Stepping alone: random actions 0.3·N(0, 1) under inference mode, as rsl-rl's rollout,
timed after warm-up steps (kernel load, CUDA-graph capture) until ``step_seconds``
have passed. With PPO: rsl-rl iterations of the checkpoint's teacher config
(``num_steps_per_env`` rollout steps, then its epochs and mini-batches of updates),
one untimed, then ``ppo_iterations`` timed; env-steps/s is the env steps the
iterations collected over their wall time. Both sync the device before reading
the clock.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
import time

import torch

from sparsetrav.core.bench.gpu.envs import build_env, checkpoint_config, on_device
from sparsetrav.core.bench.gpu.record import Clock, Record, gpu_memory

WARMUP_STEPS = 3
MIN_STEPS = 5


def stepping(env, seconds: float) -> dict:
    n = env.num_envs
    gen = torch.Generator(device=env.device).manual_seed(0)

    def act():
        return 0.3 * torch.randn(n, env.num_actions, generator=gen, device=env.device)

    with torch.inference_mode():
        for _ in range(WARMUP_STEPS):
            env.step(act())
        clock, steps = Clock(env.device), 0
        while steps < MIN_STEPS or clock.seconds() < seconds:
            env.step(act())
            steps += 1
        elapsed = clock.seconds()
    return {"steps": steps, "seconds": round(elapsed, 3), "env_steps_per_s": n * steps / elapsed}


def ppo(env, cfg, iterations: int) -> dict:
    from sparsetrav.core.learn.curve_runner import CurveRunner

    log_dir = tempfile.mkdtemp(prefix="gpu-check-ppo-")
    runner = CurveRunner(env, cfg.rsl_rl(), log_dir=log_dir, iterations=10**6,
                         device=str(env.device), progress=False)
    # No TensorBoard writer: learn() then writes no checkpoint at its end (as the bench).
    runner.logger.init_logging_writer = lambda: None
    runner.logger.writer = None
    with contextlib.redirect_stdout(io.StringIO()):
        runner.learn(num_learning_iterations=1)  # first update: optimizer state, kernels
        clock = Clock(env.device)
        runner.learn(num_learning_iterations=iterations)
        elapsed = clock.seconds()
    steps = env.num_envs * cfg.num_steps_per_env * iterations
    return {"iterations": iterations, "seconds": round(elapsed, 3),
            "env_steps_per_s": steps / elapsed,
            "iteration_s": round(elapsed / iterations, 3)}


def run(params: dict, rec: Record) -> None:
    n = params["num_envs"]
    cfg = on_device(checkpoint_config(params["checkpoint"]), params["device"],
                    params["cuda_graph"], n, tuple(params.get("task_overrides", ())))
    rec.update(num_envs=n, task=cfg.task, device=params["device"], cuda_graph=params["cuda_graph"])
    start = time.perf_counter()
    env = build_env(cfg)
    rec.update(build_s=round(time.perf_counter() - start, 2), memory_built=gpu_memory(env.device))
    rec.update(step=stepping(env, params["step_seconds"]))
    rec.update(ppo=ppo(env, cfg, params["ppo_iterations"]), memory=gpu_memory(env.device))
