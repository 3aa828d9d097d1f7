"""``generate(out, hidden, seed)``: the PM-01 on a stand, the generator's own drives, a bag.

The body is the robot plugin's MJCF with its free joint removed and the base
held 1.3 m up (a stand); the run steps MuJoCo at 200 Hz with the torques of
:mod:`.drive` under 50 Hz kinematic targets (:mod:`.motion`). The log holds
what the documented measurement model says: joint states at 50 Hz (effort =
the torque of the control step's first physics step), the commands, the
battery voltage before that step, the scene as MJCF and a config naming the
robot, its stand gains and (with a lidar) the lidar baseline. Hidden effects
(:class:`Hidden`) change the truth only. Nuisances: sensor noise and
quantization, stamp jitter, 1 % body-mass and 3 % armature errors.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field

import mujoco
import numpy as np
import yaml

from . import motion, vendor
from .bag import Bag
from .drive import Battery, DriveErrors, Drives

STAND_HEIGHT = 1.3


@dataclass
class Hidden:
    """What the truth does differently from the declared baseline (defaults: nothing).

    Attributes:
        battery: the paper's constants that differ (``k_sag``, ``t_rec``, ``v_min``, ``v_nom``).
        drive: per-joint drive errors, field -> {joint name: value} (``scale``, ``bias``,
            ``zero``, ``kp_scale``, ``kd_scale``, ``backlash``); ``latency_s`` a float.
        friction: joint name -> (Coulomb N·m, viscous N·m·s/rad) added to the body's own.
        lidar: cone-lidar departures (:class:`.cone_lidar.LidarTruth` fields).
    """

    battery: dict[str, float] = field(default_factory=dict)
    drive: dict = field(default_factory=dict)
    friction: dict[str, tuple[float, float]] = field(default_factory=dict)
    lidar: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Sensors:
    q_noise: float = 2e-4
    q_quant: float = 2 * np.pi / 2 ** 17
    qd_noise: float = 0.01
    effort_noise: float = 0.05
    effort_quant: float = 0.01
    v_noise: float = 0.02
    v_quant: float = 0.01
    jitter_s: float = 3e-4
    mass_error: float = 0.01
    armature_error: float = 0.03


def stand_spec(extra_geoms=None) -> mujoco.MjSpec:
    """The robot's MjSpec with the base welded at STAND_HEIGHT (plus static ``extra_geoms``)."""
    # The robot's body only (the hardware package's model builder), no simulator code.
    from sparsetrav.hardware.pm01.model import PM01ModelConfig, build_pm01_spec

    spec = build_pm01_spec(PM01ModelConfig())
    base = spec.worldbody.first_body()
    for joint in list(base.joints):
        if joint.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(joint)
    base.pos = [0.0, 0.0, STAND_HEIGHT]
    for key in list(spec.keys):
        spec.delete(key)
    spec.option.timestep = vendor.PHYSICS_DT
    if extra_geoms is not None:
        extra_geoms(spec)
    return spec


def _errors(hidden: Hidden) -> DriveErrors:
    err = DriveErrors()
    index = {n: i for i, n in enumerate(vendor.JOINTS)}
    for name, per_joint in hidden.drive.items():
        if name == "latency_s":
            err.latency_s = float(per_joint)
            continue
        arr = getattr(err, name)
        for joint, value in per_joint.items():
            arr[index[joint]] = float(value)
    return err


def _q(x: np.ndarray, step: float) -> np.ndarray:
    return np.round(x / step) * step


def generate(out: str | pathlib.Path, hidden: Hidden | dict | None = None, seed: int = 0,
             duration_s: float = 10.0, lidar=None, sensors: Sensors | None = None,
             amplitude: float = 0.3, target_margin: float = 0.06,
             proprio: bool = True) -> pathlib.Path:
    """Write the log to ``out``; ``lidar`` (a :class:`.cone_lidar.ConeLidar`) adds frames;
    ``proprio=False`` leaves the joint topics and the battery out (a lidar-only log)."""
    hidden = Hidden(**hidden) if isinstance(hidden, dict) else (hidden or Hidden())
    sensors = sensors or Sensors()
    rng = np.random.default_rng(seed)
    spec = stand_spec(lidar.add_scene if lidar is not None else None)
    scene_xml = spec.to_xml()
    model = spec.compile()
    jid = [model.joint(n).id for n in vendor.JOINTS]
    qadr = np.array([model.jnt_qposadr[j] for j in jid])
    dof = np.array([model.jnt_dofadr[j] for j in jid])
    act = np.array([next(a for a in range(model.nu) if model.actuator_trnid[a, 0] == j)
                    for j in jid])
    for name, (coulomb, viscous) in hidden.friction.items():
        d = model.jnt_dofadr[model.joint(name).id]
        model.dof_frictionloss[d] += coulomb
        model.dof_damping[d] += viscous
    model.body_mass[1:] *= 1 + sensors.mass_error * rng.standard_normal(model.nbody - 1)
    model.dof_armature[:] *= 1 + sensors.armature_error * rng.standard_normal(model.nv)
    data = mujoco.MjData(model)
    mujoco.mj_setConst(model, data)
    data.qpos[qadr] = vendor.DEFAULT_Q
    mujoco.mj_forward(model, data)

    battery = Battery(**hidden.battery)
    drives = Drives(_errors(hidden), battery, vendor.DEFAULT_Q.copy())
    steps = round(duration_s / vendor.CONTROL_DT)
    t = np.arange(steps) * vendor.CONTROL_DT
    lower, upper = model.jnt_range[jid, 0], model.jnt_range[jid, 1]
    cmd = motion.targets(rng, t, lower, upper, amplitude, target_margin)
    config = {"robot": "pm01", "gains": "stand", "stand": True}
    if lidar is not None:
        config.update(lidar.config)
    names, t0 = list(vendor.JOINTS), 1_000_000_000
    with Bag(out) as bag:
        bag.text("/sparsetrav/config", 1, yaml.safe_dump(config))
        bag.text("/sparsetrav/scene", 1, scene_xml)
        for k in range(steps if proprio else 0):
            q, qd, volts = data.qpos[qadr].copy(), data.qvel[dof].copy(), battery.v
            drives.command(t[k], cmd[k])
            effort = None
            for i in range(vendor.SUBSTEPS):
                tau = drives.torque(t[k] + i * vendor.PHYSICS_DT, data.qpos[qadr],
                                    data.qvel[dof])
                if i == 0:
                    effort = tau.copy()
                data.ctrl[:] = 0.0
                data.ctrl[act] = tau
                mujoco.mj_step(model, data)
            j = len(names)
            zero = drives.err.zero  # the encoder reads q + zero
            q_meas = _q(q + zero + sensors.q_noise * rng.standard_normal(j), sensors.q_quant)
            qd_meas = qd + sensors.qd_noise * rng.standard_normal(j)
            e_meas = _q(effort + sensors.effort_noise * rng.standard_normal(j),
                        sensors.effort_quant)
            v_meas = float(_q(np.array(volts + sensors.v_noise * rng.standard_normal()),
                              sensors.v_quant))
            ns = t0 + round(t[k] * 1e9)
            stamp = ns + round(sensors.jitter_s * 1e9 * rng.standard_normal())
            bag.joints("/joint_states", stamp, names, q_meas, qd_meas, e_meas, log_ns=ns)
            bag.joints("/joint_commands", ns, names, cmd[k])
            bag.battery(stamp, v_meas, log_ns=ns)
        if lidar is not None:
            lidar.write(bag, model, t0, duration_s, hidden.lidar, seed)
    return pathlib.Path(out)
