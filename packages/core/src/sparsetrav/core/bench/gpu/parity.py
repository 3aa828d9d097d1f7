"""Stage ``parity``: a task on the warp device against the CPU backend, same states and actions.

The settings are the warp-CPU parity test's (``tests/core/test_warp_backend.py``
imports them from here); the window, bound and terrain are the task's own
(``TaskSpec.backend_parity``, where the task says how they were measured): 2 envs,
seed 3, DR on, actions 0.2·N(0, 1), lidar ``e1r-clean``, and every ``window``
control steps the warp state is set to the CPU backend's, so each window starts
from the same state. A window's worst |qpos_cpu − qpos_warp| must stay under the
task's bound, both backends must end the same episodes, the per-env reward sums
agree within 5 % + 0.5, and E1R frames cast at the same state differ in at most
0.5 % of pixels.
"""

from __future__ import annotations

import time

import torch

from sparsetrav.core.bench.gpu.record import Record, finite
from sparsetrav.core.plugins import BackendParity

SEED, NUM_ENVS = 3, 2
REWARD_RTOL, REWARD_ATOL = 0.05, 0.5  # episode-sum per env over the steps
SAME_STATE_PIXELS = 0.005  # share of E1R pixels allowed to differ at the same state
TRAJECTORY_PIXELS = 0.03  # mean share along the run


def compared_tasks() -> list[str]:
    """The registered tasks that declare a :class:`BackendParity` (sorted by name)."""
    from sparsetrav.core.plugins import get_registry

    reg = get_registry()
    return [n for n in reg.names("task") if reg.get("task", n).backend_parity is not None]


def parity_of(task: str) -> BackendParity:
    """The task's declared bound against the CPU backend (``TaskSpec.backend_parity``)."""
    from sparsetrav.core.plugins import get_registry

    parity = get_registry().get("task", task).backend_parity
    if parity is None:
        raise ValueError(f"--task {task}: its TaskSpec declares no backend_parity; give it a "
                         "BackendParity(window, max_dqpos, overrides) or compare one of "
                         f"{', '.join(compared_tasks())}")
    return parity


def lidar_of(env):
    """A second E1R on the env's backend, configured as the task's (to cast on demand)."""
    from sparsetrav.core.config import apply_overrides
    from sparsetrav.core.plugins import get_registry

    spec = get_registry().get("sensor", env.task.config.lidar_sensor)
    config = apply_overrides(spec.default_config(), env.task.config.lidar_overrides)
    return spec.build(config)(env.backend)


def differing_pixels(frame_a: torch.Tensor, frame_b: torch.Tensor) -> float:
    """Share of pixels whose validity or range (by > 1 cm) differs (range channel)."""
    ra, rb = frame_a[..., 3].cpu(), frame_b[..., 3].cpu()
    bad = ((ra >= 0) != (rb >= 0)) | ((ra - rb).abs() > 0.01)
    return bad.double().mean().item()


def make_pair(task: str, device: str, cuda_graph: bool, *extra: str):
    """The task on the CPU backend and on warp's ``device``, same seed and overrides."""
    from sparsetrav.core.env.factory import make_env

    common = [f"env.seed={SEED}", *parity_of(task).overrides, "task.lidar_sensor=e1r-clean", *extra]
    flag = "true" if cuda_graph else "false"
    cpu = make_env(task, NUM_ENVS, [*common, "env.sim.backend=cpu"])
    warp = make_env(task, NUM_ENVS, [*common, "env.sim.backend=warp",
                                     f"env.sim.device={device}", f"env.sim.cuda_graph={flag}"])
    return cpu, warp


def compare(cpu, warp, steps: int, window: int, rec: Record | None = None) -> dict:
    """Step both envs ``steps`` control steps; the figures (also into ``rec`` every window)."""
    dev = warp.device
    lidar_cpu, lidar_warp = lidar_of(cpu), lidar_of(warp)
    gen = torch.Generator().manual_seed(0)
    n = cpu.num_envs
    out = {"steps_done": 0, "max_dqpos": 0.0, "same_state_pixels": 0.0, "first_done_mismatch": None}
    along, sum_cpu, sum_warp = [], torch.zeros(n), torch.zeros(n)
    start = time.perf_counter()
    for k in range(steps):
        if k % window == 0:
            if k:
                warp.backend.set_state(None, cpu.backend.qpos.to(dev), cpu.backend.qvel.to(dev))
            lidar_cpu.reset(capture=True)
            lidar_warp.reset(capture=True)
            out["same_state_pixels"] = max(out["same_state_pixels"], differing_pixels(
                lidar_cpu.update().data, lidar_warp.update().data))
            if rec is not None and k:
                rec.update(**_figures(out, along, sum_cpu, sum_warp, start))
        actions = 0.2 * torch.randn(n, cpu.num_actions, generator=gen)
        obs_c, r_c, done_c, _ = cpu.step(actions)
        obs_w, r_w, done_w, _ = warp.step(actions.to(dev))
        if out["first_done_mismatch"] is None and not torch.equal(done_c, done_w.cpu()):
            out["first_done_mismatch"] = k
        dq = (cpu.backend.qpos - warp.backend.qpos.double().cpu()).abs().max().item()
        out["max_dqpos"] = max(out["max_dqpos"], dq)
        along.append(differing_pixels(obs_c["lidar"], obs_w["lidar"]))
        sum_cpu += r_c
        sum_warp += r_w.cpu()
        out["steps_done"] = k + 1
    figures = _figures(out, along, sum_cpu, sum_warp, start)
    if rec is not None:
        rec.update(**figures)
    return figures


def _figures(out: dict, along: list[float], sum_cpu, sum_warp, start: float) -> dict:
    return {**out, "reward_sum_cpu": sum_cpu.tolist(), "reward_sum_warp": sum_warp.tolist(),
            "pixels_along_mean": finite(sum(along) / len(along)) if along else None,
            "pixels_along_worst": max(along) if along else None,
            "compare_s": round(time.perf_counter() - start, 2)}


def verdict(task: str, figures: dict) -> dict:
    """Each of the parity test's criteria, and whether all hold."""
    bound = parity_of(task).max_dqpos
    sums_cpu = torch.tensor(figures["reward_sum_cpu"])
    sums_warp = torch.tensor(figures["reward_sum_warp"])
    rewards_ok = bool(((sums_warp - sums_cpu).abs()
                       <= REWARD_ATOL + REWARD_RTOL * sums_cpu.abs()).all())
    checks = {"qpos": figures["max_dqpos"] < bound,
              "episode_ends": figures["first_done_mismatch"] is None,
              "rewards": rewards_ok,
              "same_state_frames": figures["same_state_pixels"] <= SAME_STATE_PIXELS,
              "frames_along": (figures["pixels_along_mean"] or 0.0) <= TRAJECTORY_PIXELS}
    return {"bound": bound, "checks": checks, "pass": all(checks.values())}


def run(params: dict, rec: Record) -> None:
    task = params["task"]
    parity = parity_of(task)
    window, bound = parity.window, parity.max_dqpos
    rec.update(task=task, device=params["device"], num_envs=NUM_ENVS, seed=SEED,
               window=window, bound=bound, steps=params["steps"])
    start = time.perf_counter()
    cpu, warp = make_pair(task, params["device"], params["cuda_graph"])
    rec.update(build_s=round(time.perf_counter() - start, 2))
    figures = compare(cpu, warp, params["steps"], window, rec)
    rec.update(**verdict(task, figures))
