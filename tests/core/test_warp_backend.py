"""The MuJoCo Warp backend on warp's CPU device against the CPU backend.

Marked ``warp`` and left out of the default run: the first use compiles
mujoco_warp's kernels (65 CPU-seconds cold, 2.4 s from a warm cache; the file
then takes ~2 min on a loaded 2-core machine; see docs/warp_backend.md).
Run with ``pytest -m warp tests/core/test_warp_backend.py``.
"""

from __future__ import annotations

import pytest
import torch

pytest.importorskip("mujoco_warp", reason="mujoco-warp is not installed "
                    "(pip install 'sparsetrav-core[warp]'); the warp backend is optional")

from sparsetrav.core.env import DomainRandomizationConfig, EnvConfig
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sim import CpuBackend, SimConfig
from sparsetrav.core.sim.warp_backend import WarpBackend

pytestmark = pytest.mark.warp

STEPS = 100
# float32 (warp) vs float64 (CPU) physics: measured max |Δqpos| over 100 control
# steps of ducking (2 envs, seed 3, DR on) is 2.3e-5; the bound leaves a 40x margin
# for other seeds while still failing on a wrong integrator, solver setting,
# per-world field or reset.
QPOS_TOL = 1e-3  # [m or rad]
REWARD_RTOL = 5e-2
RAY_TOL = 1e-4  # [m], float32 ray casting against float64 (measured 2.6e-5)


def _pair(task: str, num_envs: int, *extra: str):
    common = ["env.seed=3", *extra]
    cpu = make_env(task, num_envs, [*common, "env.sim.backend=cpu"])
    warp = make_env(task, num_envs, [*common, "env.sim.backend=warp", "env.sim.device=cpu"])
    return cpu, warp


def test_parity_with_cpu_backend_over_100_control_steps():
    cpu, warp = _pair("ducking", 2)
    assert isinstance(warp.backend, WarpBackend) and isinstance(cpu.backend, CpuBackend)
    # Same randomization draws went into both backends' per-env fields.
    for name in ("body_mass", "geom_friction", "geom_pos"):
        torch.testing.assert_close(warp.backend.model_field(name).double(),
                                   cpu.backend.model_field(name).double(), rtol=1e-6, atol=1e-6)
    gen = torch.Generator().manual_seed(0)
    worst, rew_cpu, rew_warp = 0.0, [], []
    for _ in range(STEPS):
        actions = 0.2 * torch.randn(2, cpu.num_actions, generator=gen)
        _, r_c, done_c, _ = cpu.step(actions)
        _, r_w, done_w, _ = warp.step(actions)
        assert torch.equal(done_c, done_w), "an episode ended on one backend only"
        worst = max(worst, (cpu.backend.qpos - warp.backend.qpos.double()).abs().max().item())
        rew_cpu.append(r_c.double())
        rew_warp.append(r_w.double())
    print(f"max |qpos_cpu - qpos_warp| over {STEPS} steps: {worst:.2e}")
    assert worst < QPOS_TOL
    torch.testing.assert_close(torch.stack(rew_warp), torch.stack(rew_cpu),
                               rtol=REWARD_RTOL, atol=REWARD_RTOL)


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
