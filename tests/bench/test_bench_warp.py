"""Env-steps/s of a task on the MuJoCo Warp backend (warp's CPU device) vs the CPU backend.

Same task, seed, env count and machine; rounds interleaved (warp is the
candidate, the CPU backend the reference), lidar off so both time physics +
actuation + task only. Warp-on-CPU is a correctness device, not a fast one:
the number says what CI pays, not what a GPU gives. The CUDA case runs only
where torch and warp both see a GPU (none on the project's reference machine,
so no GPU number is recorded yet); it syncs the device before a round ends.
"""

from __future__ import annotations

import time

import pytest
import torch

pytest.importorskip("mujoco_warp", reason="mujoco-warp is not installed "
                    "(pip install 'sparsetrav-core[warp]')")

from sparsetrav.core.bench import interleaved
from sparsetrav.core.env.factory import make_env

NUM_ENVS = 64
NTHREAD = 2
STEPS = 5


@pytest.mark.benchmark(group="warp")
@pytest.mark.parametrize("task", ["ducking"])
def test_warp_cpu_device_env_step(benchmark, task):
    common = [f"env.sim.nthread={NTHREAD}", "task.lidar=false", "env.seed=0"]
    start = time.perf_counter()
    warp = make_env(task, NUM_ENVS, [*common, "env.sim.backend=warp", "env.sim.device=cpu"])
    warp.step(torch.zeros(NUM_ENVS, warp.num_actions))  # compile (or load) kernels outside timing
    build_s = time.perf_counter() - start
    cpu = make_env(task, NUM_ENVS, [*common, "env.sim.backend=cpu"])
    gen_w, gen_c = torch.Generator().manual_seed(0), torch.Generator().manual_seed(0)

    def candidate():
        for _ in range(STEPS):
            warp.step(0.3 * torch.randn(NUM_ENVS, warp.num_actions, generator=gen_w))

    def reference():
        for _ in range(STEPS):
            cpu.step(0.3 * torch.randn(NUM_ENVS, cpu.num_actions, generator=gen_c))

    rate = interleaved(benchmark, candidate, reference, NUM_ENVS * STEPS, "env-steps/s",
                       f"CpuBackend, {task}, {NUM_ENVS} envs, {NTHREAD} threads",
                       rounds=4, build_seconds=build_s, device="warp cpu")
    assert rate > 0


NUM_ENVS_GPU = 1024


def _cuda_for_warp() -> bool:
    if not torch.cuda.is_available():
        return False
    import warp

    warp.init()
    return warp.is_cuda_available()


@pytest.mark.benchmark(group="warp")
@pytest.mark.parametrize("task", ["ducking"])
def test_warp_cuda_env_step(benchmark, task):
    if not _cuda_for_warp():
        pytest.skip("no CUDA device for both torch and warp")
    common = ["task.lidar=false", "env.seed=0"]
    start = time.perf_counter()
    warp = make_env(task, NUM_ENVS_GPU, [*common, "env.sim.backend=warp",
                                         "env.sim.device=cuda:0"])
    actions = 0.3 * torch.randn(STEPS, NUM_ENVS_GPU, warp.num_actions, device=warp.device)
    warp.step(actions[0])  # compile kernels and capture the CUDA graphs outside timing
    torch.cuda.synchronize()
    build_s = time.perf_counter() - start
    cpu = make_env(task, NUM_ENVS_GPU, [*common, "env.sim.backend=cpu"])
    cpu_actions = actions.cpu()

    def candidate():
        for k in range(STEPS):
            warp.step(actions[k])
        torch.cuda.synchronize()

    def reference():
        for k in range(STEPS):
            cpu.step(cpu_actions[k])

    rate = interleaved(benchmark, candidate, reference, NUM_ENVS_GPU * STEPS, "env-steps/s",
                       f"CpuBackend, {task}, {NUM_ENVS_GPU} envs, all cores", rounds=4,
                       build_seconds=build_s, device=torch.cuda.get_device_name())
    assert rate > 0
