"""The MuJoCo Warp backend on warp's CPU device against the CPU backend.

Marked ``warp``: a plain ``pytest`` leaves it out, ``make test`` (so CI) runs it, and
``make test-warp`` runs only the warp tests. The first use compiles mujoco_warp's
kernels (~95 CPU-seconds cold for all warp tests, ~2 s from a warm cache in
``WARP_CACHE_PATH``; docs/warp_backend.md, "CI", has what the file costs).
Without mujoco-warp (not installed, or no warp-lang wheel for the platform) the
file skips with the reason.
"""

from __future__ import annotations

import pytest
import torch

try:
    import mujoco_warp  # noqa: F401
except Exception as exc:  # not installed, or no warp-lang build for this platform
    pytest.skip(f"mujoco_warp unavailable ({type(exc).__name__}: {exc}); the warp backend is "
                "optional: pip install -e 'packages/core[warp]' (Linux x86_64/aarch64, macOS "
                "arm64, Windows x64)", allow_module_level=True)

from sparsetrav.core.bench.gpu.parity import (
    REWARD_ATOL,
    REWARD_RTOL,
    SAME_STATE_PIXELS,
    TRAJECTORY_PIXELS,
    compared_tasks,
    parity_of,
)
from sparsetrav.core.bench.gpu.parity import differing_pixels as _differing_pixels
from sparsetrav.core.bench.gpu.parity import lidar_of as _lidar
from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sim import CpuBackend, SimConfig
from sparsetrav.core.sim.warp_backend import WarpBackend

pytestmark = pytest.mark.warp

STEPS = 100
# Per task: control steps between re-syncs of the warp state to the CPU state, and
# the bound on max |qpos_cpu - qpos_warp| [m or rad] within a window (2 envs, seed 3,
# DR on, actions 0.2·N(0, 1)). Ducking is re-synced every control step: its stance
# is decided by contact events that a 1e-7 state difference can flip. Measured
# (balance assist on, its default): free-running, env 0 jumps from 1.5e-7 to 2.1e-3
# in the last substep of control step 5, where a foot-box corner is 7.2e-8 m inside
# the floor on the CPU backend and above it on warp; MuJoCo (float64) stepping warp's
# state from there gives warp's result (qvel within 2.2e-5, 0.42 rad/s from the
# CPU's), and the CPU backend against itself with N(0, 1e-7) added to qpos every
# substep flips the same contact in 5 of 10 draws (2.11e-3); with the assist off, 2
# of 3 draws flip other contacts (steps 59-60, up to 4.9e-3). So the free run's
# 3.7e-6 without the assist was luck, not a tighter agreement. The assist's wrench
# agrees to float32 precision (test below). Re-synced every step: 1.9e-6. Bound
# 1e-4: 50x that, under the ~2e-3 a flipped contact or a wrong force makes in one
# step, and a misplaced terrain, start or reset moves qpos by decimetres. The
# ladder tasks cannot run free either: mujoco_warp's
# contact manifolds differ from MuJoCo's for box-box (2 contacts where MuJoCo makes
# 4: feet and hooks against the ladder's post boxes) and cylinder-box edges (an
# extra contact with another normal: hooks on bars), a per-step gap of ~4e-4 while
# hanging that the dynamics amplify (free-running, jump_up and jump_down end an
# episode on one backend only). Re-synced every 10 steps, measured 1.25e-2
# brachiate, 7.4e-3 jump_down and, for the tasks that start beside the posts,
# 7.2e-2 jump_up and 5.2e-2 traverse (seed-sensitive: another seed gave 0.28, and
# traverse episodes that end on one backend only). A misplaced terrain, start or
# reset ends episodes differently, changes the variants drawn or the lidar frames.
# Each task declares its (window, bound, terrain) as TaskSpec.backend_parity, which the
# GPU check (scripts/gpu_check.sh) runs on CUDA against the same bounds.
# Ladder tasks: four variants on one curriculum level, so the two envs draw
# different ones (2 and 0, or 0 and 3) and per-world terrain is part of the comparison.
# Ducking keeps two (its per-world terrain is checked by the ray test): with four, env 1
# of seed 3 starts with its feet 2 cm inside each other, a box-box contact (see above).
# Rewards (REWARD_RTOL/ATOL): episode-sum per env over the 100 steps (<= 2.5%).
# E1R frames (range channel; a pixel differs when its validity or range (> 1 cm)
# does): cast at the same state they are identical (measured 0 pixels in every task;
# allowed: rays grazing an edge), SAME_STATE_PIXELS 0.5%. The frames in the observations
# follow the re-synced trajectories: measured mean over steps <= 0.9%, worst frame 9%
# (seed 4); TRAJECTORY_PIXELS is 3% (mean over the 100 steps).
RAY_TOL = 1e-4  # [m], float32 ray casting against float64 (measured 2.6e-5)


def _pair(task: str, num_envs: int, *extra: str):
    common = ["env.seed=3", *extra]
    cpu = make_env(task, num_envs, [*common, "env.sim.backend=cpu"])
    warp = make_env(task, num_envs, [*common, "env.sim.backend=warp", "env.sim.device=cpu"])
    return cpu, warp


def test_every_paper_task_declares_its_backend_parity():
    # A task that drops its BackendParity silently leaves the parity test and the GPU check.
    assert {"ducking", "brachiate", "jump_up", "jump_down", "traverse"} <= set(compared_tasks())


@pytest.mark.parametrize("task", compared_tasks())
def test_task_parity_with_cpu_backend_over_100_control_steps(task):
    parity = parity_of(task)
    window, qpos_tol = parity.window, parity.max_dqpos
    # e1r-clean: the training noise model draws per hit, so one grazing ray would
    # desynchronise the shared generator (and every later draw) between backends.
    cpu, warp = _pair(task, 2, *parity.overrides, "task.lidar_sensor=e1r-clean")
    assert isinstance(warp.backend, WarpBackend) and isinstance(cpu.backend, CpuBackend)
    # Same randomization draws went into both backends' per-env fields.
    for name in ("body_mass", "geom_friction", "geom_pos"):
        torch.testing.assert_close(warp.backend.model_field(name).double(),
                                   cpu.backend.model_field(name).double(), rtol=1e-6, atol=1e-6)
    lidar_cpu, lidar_warp = _lidar(cpu), _lidar(warp)
    gen = torch.Generator().manual_seed(0)
    worst, same_state, along = 0.0, 0.0, []
    sum_cpu, sum_warp = torch.zeros(2), torch.zeros(2)
    for k in range(STEPS):
        if k % window == 0:
            if k:
                warp.backend.set_state(None, cpu.backend.qpos, cpu.backend.qvel)
            lidar_cpu.reset(capture=True)
            lidar_warp.reset(capture=True)
            same_state = max(same_state, _differing_pixels(lidar_cpu.update().data,
                                                           lidar_warp.update().data))
        actions = 0.2 * torch.randn(2, cpu.num_actions, generator=gen)
        obs_c, r_c, done_c, _ = cpu.step(actions)
        obs_w, r_w, done_w, _ = warp.step(actions)
        assert torch.equal(done_c, done_w), f"step {k}: an episode ended on one backend only"
        worst = max(worst, (cpu.backend.qpos - warp.backend.qpos.double()).abs().max().item())
        along.append(_differing_pixels(obs_c["lidar"], obs_w["lidar"]))
        sum_cpu += r_c
        sum_warp += r_w
    print(f"{task}: max |dqpos| {worst:.2e} (windows of {window}), rewards {sum_cpu.tolist()} "
          f"vs {sum_warp.tolist()}, differing lidar pixels {same_state:.4f} same state, "
          f"{sum(along) / STEPS:.4f} mean along the run (worst frame {max(along):.4f})")
    assert worst < qpos_tol
    torch.testing.assert_close(sum_warp, sum_cpu, rtol=REWARD_RTOL, atol=REWARD_ATOL)
    assert same_state <= SAME_STATE_PIXELS
    assert sum(along) / STEPS <= TRAJECTORY_PIXELS


WRENCH_STEPS = 12
WRENCH_RTOL, WRENCH_ATOL = 1e-5, 1e-2  # [N, N·m]; measured 3.1e-4 N (wrenches up to ~140 N)


def test_balance_assist_wrench_matches_cpu_backend_from_the_same_state():
    # The assist reads outputs (base and foot xpos), qvel and the env's foot velocities
    # (from xpos across the last step); on the warp backend those are float64 mirrors
    # pulled after each call. From the same state, after construction, a step, a
    # set_state and an env reset, both backends must write the same base wrench up to
    # float32 rounding of the inputs (1e-7 m · 1000 N/m, 5e-6 m/s · 150 N·s/m). A stale
    # or misplaced input moves it by newtons (one substep of base motion: ~0.5 N).
    cpu, warp = _pair("ducking", 2, *parity_of("ducking").overrides, "task.lidar=false")
    assert cpu.assist.cfg.enabled and warp.assist.cfg.enabled
    base = cpu.ids.base
    gen = torch.Generator().manual_seed(0)
    worst = 0.0
    for k in range(WRENCH_STEPS):
        if k == WRENCH_STEPS // 2:  # a new episode in env 1 only, on both
            for env in (cpu, warp):
                env._reset(torch.tensor([1]))
        for env in (cpu, warp):
            env.assist.apply(env)
        w_cpu = cpu.backend.xfrc_applied[:, base].clone()
        w_warp = warp.backend.xfrc_applied[:, base].double()
        assert w_cpu.abs().max() > 10.0, "the assist is off or faded: nothing compared"
        torch.testing.assert_close(w_warp, w_cpu, rtol=WRENCH_RTOL, atol=WRENCH_ATOL,
                                   msg=lambda m, k=k: f"control step {k}: {m}")
        worst = max(worst, (w_warp - w_cpu).abs().max().item())
        actions = 0.2 * torch.randn(2, cpu.num_actions, generator=gen)
        cpu.step(actions)
        warp.step(actions)
        # The same state again for the next wrench (the trajectories may part, see above).
        warp.backend.set_state(None, cpu.backend.qpos, cpu.backend.qvel)
    print(f"balance assist: max |wrench_cpu - wrench_warp| {worst:.2e} over {WRENCH_STEPS} steps")


def test_rays_match_cpu_backend_with_per_env_groups():
    env = make_env("ducking", 2, ["env.seed=1"])
    cpu = env.backend
    warp = WarpBackend(env.model, 2, SimConfig(backend="warp"))
    for name in ("geom_pos", "geom_quat", "geom_size", "geom_group"):
        warp.model_field(name).copy_(cpu.model_field(name).to(warp.model_field(name).dtype))
    warp.set_const()
    warp.set_state(None, cpu.qpos, cpu.qvel)
    gen = torch.Generator().manual_seed(0)
    origins = cpu.xpos[:, 1:2] + torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64)
    directions = torch.nn.functional.normalize(torch.randn(2, 512, 3, generator=gen), dim=-1)
    directions = directions.double()
    for group in (None, (1, 0, 0, 0, 0, 0), (1, 1, 1, 0, 0, 0)):
        d_cpu, g_cpu = cpu.ray(origins, directions, geomgroup=group)
        d_w, g_w = warp.ray(origins, directions, geomgroup=group)
        assert torch.equal(g_w.long(), g_cpu.long()), f"geomgroup={group}: other geoms hit"
        hit = g_cpu >= 0
        assert hit.any() and (~hit).any()
        torch.testing.assert_close(d_w.double()[hit], d_cpu[hit], atol=RAY_TOL, rtol=0)
    # A selection of envs gets the same answers as the full cast.
    d_one, _ = warp.ray(origins[1:], directions[1:], env_ids=[1])
    torch.testing.assert_close(d_one, warp.ray(origins, directions)[0][1:])


def test_randomization_writes_per_world_model_arrays():
    env = make_env("ducking", 3, ["env.sim.backend=warp", "env.seed=5"])
    b = env.backend
    robot = env.ids.robot_bodies
    for name in ("body_mass", "body_inertia", "body_ipos", "geom_friction", "geom_solref",
                 "dof_armature", "dof_frictionloss"):
        field = b.model_field(name)
        array = getattr(b._m, name)
        assert array.shape[0] == 3, f"{name}: mujoco_warp array not batched per world"
        # The raw view is the array the kernels read; the float64 field was pushed into it.
        raw = b._fields[name][0]
        assert raw.data_ptr() == array.ptr
        torch.testing.assert_close(raw.double(), field, rtol=1e-6, atol=1e-7)
        if torch.as_tensor(getattr(env.model, name)).abs().sum() > 0:  # scaling 0 keeps 0
            assert not torch.equal(field[0], field[1]), f"{name}: worlds 0 and 1 identical"
    nominal = torch.as_tensor(env.model.body_mass)[robot]
    assert not torch.allclose(b.model_field("body_mass")[:, robot].double(), nominal.expand(3, -1))
    # set_const propagated the new masses into each world's derived constants.
    subtree = torch.from_numpy(b._m.body_subtreemass.numpy()).double()
    torch.testing.assert_close(subtree[:, 0], b.model_field("body_mass").sum(dim=1),
                               rtol=1e-5, atol=1e-4)


def test_state_dict_resumes_bit_exactly():
    env = make_env("ducking", 2, ["env.sim.backend=warp"])
    b = env.backend
    gen = torch.Generator().manual_seed(0)
    ctrl = 5.0 * torch.randn(8, 2, b.ctrl.shape[1], generator=gen)
    for k in range(3):
        b.ctrl[:] = ctrl[k]
        b.step(4)
    saved = b.state_dict()
    traj = []
    for k in range(3, 8):
        b.ctrl[:] = ctrl[k]
        b.step(4)
        traj.append(b.qpos.clone())
    b.load_state_dict(saved)
    for k in range(3, 8):
        b.ctrl[:] = ctrl[k]
        b.step(4)
        assert torch.equal(b.qpos, traj[k - 3])


def test_reset_refreshes_outputs_as_the_cpu_backend_does():
    """After a reset the outputs (body poses, sensors) are the reset state's, as after the
    CPU backend's reset (mj_forward); the env not reset keeps what its last step left."""
    env = make_env("ducking", 2, ["env.randomization.enabled=false"])
    cpu, warp = env.backend, WarpBackend(env.model, 2, SimConfig(backend="warp"))
    for b in (cpu, warp):
        b.reset(None, keyframe=env.robot.scene_keyframes["standing"])
        b.ctrl[:] = 3.0
        b.step(20)
    moved = warp.output("xpos").clone()
    for b in (cpu, warp):
        b.reset([0], keyframe=env.robot.scene_keyframes["standing"])
    torch.testing.assert_close(warp.output("xpos")[0], cpu.output("xpos")[0], atol=1e-5, rtol=0)
    torch.testing.assert_close(warp.site_xpos[0], cpu.site_xpos[0], atol=1e-5, rtol=0)
    # Sensors (contact forces: the backends' box-box manifolds differ, docs/warp_backend.md)
    # against warp's own forward at the same state.
    after_reset = warp.sensordata[0].clone()
    warp.forward([0])
    torch.testing.assert_close(after_reset, warp.sensordata[0], atol=1e-4, rtol=1e-5)
    assert torch.equal(warp.output("xpos")[1], moved[1])
    assert not torch.allclose(moved[0], warp.output("xpos")[0], atol=1e-3)
    assert torch.equal(warp.ctrl[0], torch.zeros_like(warp.ctrl[0]))


def test_contact_and_row_overflow_names_the_setting():
    from sparsetrav.core.sim.warp_capacity import default_njmax

    env = make_env("ducking", 1, ["env.randomization.enabled=false"])
    # The model-derived default: friction loss on every dof, the limits and 48 contacts
    # of 4 pyramidal rows; mujoco_warp's own (64) overflowed in jump_up.
    assert default_njmax(env.model, 48) >= env.model.nv + 48 * 4 > 64
    small = WarpBackend(env.model, 1, SimConfig(backend="warp", njmax=4))
    small.qpos[:] = env.backend.qpos  # standing: both feet on the floor
    for _ in range(3):
        small.step()
    with pytest.raises(RuntimeError, match=r"raise sim\.njmax \(now 4\)"):
        small.check_capacity()


def test_unknown_field_and_bad_device_name_the_fix():
    env = make_env("ducking", 1, ["env.sim.backend=warp"])
    with pytest.raises(KeyError, match="per-world model field"):
        env.backend.model_field("jnt_type")
    with pytest.raises(ValueError, match=r"sim\.device"):
        WarpBackend(env.model, 1, SimConfig(backend="warp", device="cuda:7"))


def test_traverse_runs_two_ppo_iterations(tmp_path):
    from rsl_rl.runners import OnPolicyRunner

    from sparsetrav.core.env import SparsetravEnv
    from sparsetrav.core.learn.train_config import TrainConfig

    spec = get_registry().get("task", "traverse")
    task = spec.factory(spec.config(terrain_variants=2, lidar=False, episode_length_s=0.5))
    cfg = EnvConfig(num_envs=4, sim=SimConfig(backend="warp"),
                    randomization=DomainRandomizationConfig(enabled=True))
    env = SparsetravEnv(task, cfg)
    train_cfg = TrainConfig.smoke(("proprio", "command", "privileged", "phase")).rsl_rl()
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(tmp_path), device="cpu")
    runner.learn(num_learning_iterations=2)
    assert runner.current_learning_iteration >= 1
