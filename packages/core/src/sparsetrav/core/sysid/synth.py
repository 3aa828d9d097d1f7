"""Synthetic logs: the simulator on the test stand with effects switched on, plus nuisances.

The robot (fixed base, :mod:`.stand`) follows a random multi-sine around its
default pose under the ``stand`` gains through the full actuation pipeline at
200 Hz; the log holds 50 Hz joint states (effort = the torque delivered in the
control step's first substep), commands, battery voltage (before that
substep), the scene MJCF and the config YAML of the *baseline* (the effects are
hidden: the log does not say what was switched on).

Nuisances a real log has: encoder/velocity/torque/voltage noise and
quantization, stamp jitter, and mass / armature errors of the simulated truth
against the scene written to the log.
"""

from __future__ import annotations

import dataclasses
import pathlib
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
import torch
import yaml

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.config.schema import to_data
from sparsetrav.core.logs import LogWriter
from sparsetrav.core.sim.backend import SimConfig
from sparsetrav.core.sim.cpu import CpuBackend
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.stand import build_stand_spec


@dataclass(frozen=True)
class SynthConfig:
    """Attributes:
        robot: robot plugin name. gains: its joint-table gain profile.
        duration_s: log length, s. amplitude: multi-sine amplitude about the default pose, rad.
        q_noise, qd_noise, effort_noise, voltage_noise: Gaussian sensor noise (rad, rad/s,
            N·m, V). q_quant, effort_quant, voltage_quant: quantization steps.
        jitter_s: std of the header-stamp jitter, s.
        mass_error, armature_error: relative std of the truth's body masses / armatures.
    """

    robot: str = "pm01"
    gains: str = "stand"
    duration_s: float = 20.0
    amplitude: float = 0.3
    q_noise: float = 2e-4
    qd_noise: float = 0.01
    effort_noise: float = 0.05
    voltage_noise: float = 0.02
    q_quant: float = 2 * np.pi / 2**16
    effort_quant: float = 0.01
    voltage_quant: float = 0.01
    jitter_s: float = 3e-4
    mass_error: float = 0.02
    armature_error: float = 0.05


def _quantize(x: np.ndarray, step: float) -> np.ndarray:
    return np.round(x / step) * step if step > 0 else x


def _targets(rng: np.random.Generator, default: np.ndarray, lower: np.ndarray,
             upper: np.ndarray, amplitude: float, t: np.ndarray) -> np.ndarray:
    """(T, J) multi-sine targets, 3 tones in 0.2..1.5 Hz per joint, inside 90% of the range."""
    j = default.size
    freq = rng.uniform(0.2, 1.5, size=(3, j))
    phase = rng.uniform(0, 2 * np.pi, size=(3, j))
    wave = np.sin(2 * np.pi * freq[None] * t[:, None, None] + phase[None]).sum(1) / 3
    span = np.minimum(amplitude, 0.45 * (upper - lower))
    return np.clip(default + span * wave, lower + 0.05 * (upper - lower),
                   upper - 0.05 * (upper - lower))


def synthesize(out: str | pathlib.Path, effects: Mapping[str, Mapping[str, float]] | None = None,
               seed: int = 0, cfg: SynthConfig | None = None, registry=None,
               truth_hook=None, extra=None) -> pathlib.Path:
    """Write a synthetic log to ``out`` with ``effects`` (name -> params) hidden in the truth.

    ``truth_hook(pipeline, model)`` may alter the truth beyond the library (tests use
    it for out-of-library effects such as backlash); it returns a per-substep
    callable ``(q, qd, tau) -> tau`` or None.
    ``extra`` adds other sensors (perception's lidar synth): an object with
    ``add_scene(spec)`` (static geometry, before the scene is written and compiled),
    ``config`` (a dict merged into ``/sparsetrav/config``) and
    ``write(writer, model, t0_ns, duration_s)`` (called before the bag is closed).
    """
    from sparsetrav.core.plugins import get_registry

    cfg = cfg or SynthConfig()
    registry = registry or get_registry()
    library = load_library(registry)
    rng = np.random.default_rng(seed)
    robot = registry.get("robot", cfg.robot)
    spec = build_stand_spec(robot)
    if extra is not None:
        extra.add_scene(spec)
    scene_xml = spec.to_xml()
    model = spec.compile()
    baseline = robot.actuation()
    truth_act = baseline
    names = list(robot.joint_names)
    dof_ids = [model.jnt_dofadr[model.joint(n).id] for n in names]
    for name, params in (effects or {}).items():
        if name not in library:
            raise ValueError(f"unknown effect {name!r}; the library has {sorted(library)}")
        effect = library[name]
        values = effect.check(params)
        if effect.apply_actuation is not None:
            truth_act = effect.apply_actuation(truth_act, values)
        if effect.apply_model is not None:
            effect.apply_model(model, values, dof_ids)
        if effect.apply_actuation is None and effect.apply_model is None:
            raise ValueError(f"effect {name!r} acts on the lidar; synthesize lidar logs with "
                             "sparsetrav.perception.effects.synth")
    body = slice(1, model.nbody)
    model.body_mass[body] *= 1 + cfg.mass_error * rng.standard_normal(model.nbody - 1)
    model.dof_armature[:] *= 1 + cfg.armature_error * rng.standard_normal(model.nv)
    mujoco.mj_setConst(model, mujoco.MjData(model))

    joints = robot.joint_table(gains=cfg.gains)
    pipeline = ActuationPipeline(truth_act, num_envs=1, joints=joints)
    backend = CpuBackend(model, 1, SimConfig(dt=truth_act.dt, nthread=1))
    qadr = np.array([model.jnt_qposadr[model.joint(n).id] for n in names])
    default = joints.default_pos.numpy()
    backend.qpos[0, qadr] = torch.from_numpy(default)
    backend.forward()
    hook = truth_hook(pipeline, model) if truth_hook is not None else None
    steps = round(cfg.duration_s / truth_act.control_dt)
    t = np.arange(steps) * truth_act.control_dt
    targets = _targets(rng, default, joints.pos_lower.numpy(), joints.pos_upper.numpy(),
                       cfg.amplitude, t)
    dof = torch.from_numpy(np.asarray(dof_ids))
    qidx = torch.from_numpy(qadr)
    config_yaml = yaml.safe_dump({"robot": cfg.robot, "gains": cfg.gains,
                                  "actuation": to_data(baseline), "synthetic": True,
                                  "stand": True, **(extra.config if extra is not None else {})})
    out = pathlib.Path(out)
    with LogWriter(out, flush_interval_s=None) as writer:
        writer.write_config(1, config_yaml)
        writer.write_scene(1, scene_xml)
        t0 = 1_000_000_000
        for k in range(steps):
            q = backend.qpos[:, qidx].clone()
            qd = backend.qvel[:, dof].clone()
            volt = float(pipeline.voltage[0])
            pipeline.set_targets(torch.from_numpy(targets[k][None]))
            effort = None
            for i in range(truth_act.substeps):
                tau = pipeline.torque(backend.qpos[:, qidx], backend.qvel[:, dof])
                if hook is not None:
                    tau = hook(backend.qpos[:, qidx], backend.qvel[:, dof], tau)
                if i == 0:
                    effort = tau[0].numpy().copy()
                backend.ctrl[0, :] = 0.0
                backend.ctrl[0, torch.arange(len(names))] = tau[0]
                backend.step(1, refresh=False)
            # The encoder reads q + δ (zero offset): that is what the log holds.
            zero = pipeline.offsets.zero_offset[0].numpy() if pipeline.offsets.enabled else 0.0
            q_meas = _quantize(q[0].numpy() + zero + cfg.q_noise * rng.standard_normal(len(names)),
                               cfg.q_quant)
            qd_meas = qd[0].numpy() + cfg.qd_noise * rng.standard_normal(len(names))
            e_meas = _quantize(effort + cfg.effort_noise * rng.standard_normal(len(names)),
                               cfg.effort_quant)
            v_meas = float(_quantize(np.array(volt + cfg.voltage_noise * rng.standard_normal()),
                                     cfg.voltage_quant))
            stamp = t0 + round((t[k] + cfg.jitter_s * rng.standard_normal()) * 1e9)
            receive = t0 + round(t[k] * 1e9)
            writer.write_joint_state(stamp, names, q_meas, qd_meas, e_meas, receive_ns=receive)
            writer.write_joint_command(t0 + round(t[k] * 1e9), names, targets[k])
            writer.write_battery(stamp, v_meas, float("nan"), receive_ns=receive)
        if extra is not None:
            extra.write(writer, model, t0, cfg.duration_s)
    return out


def synth_config_with(**changes) -> SynthConfig:
    return dataclasses.replace(SynthConfig(), **changes)
