"""The PM-01 in MuJoCo as a robot that takes joint commands: what ``sim`` and ``sim-robot`` run.

Built from the project's own pieces: the registered robot's scene (plus an
optional registered terrain), the CPU backend, the actuation pipeline (PD →
DC-motor envelope × battery factor → effort clip, battery and thermal stepped
at 200 Hz) and the registered lidar sensor. One :meth:`SimRobot.step` is one
physics step (the pipeline runs with one substep per call), so commands that
arrive between control ticks act from the next physics step, as on hardware.

Before the first command the robot holds its scene's keyframe with the
robot's hold gains (its own controller, as a real robot stands in its stand
mode). Commanded gains are applied as per-joint scales of the joint table's
gains (the pipeline's PD ``kp_scale`` / ``kd_scale``).

The lidar behaves like a driver: frames at 10 Hz of sim time, organized
(azimuth, elevation), x y z in the mounted sensor frame, NaN where there is no
return within the sensor's maximum range. The policy's 0.3–1.5 m gate is
*not* applied here; the deploy loop applies it
(:mod:`~sparsetrav.hardware.pm01.deploy.lidar_grid`), as it must on the robot.
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np
import torch

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.plugins import Registry, get_registry
from sparsetrav.core.scene import SceneBuilder
from sparsetrav.core.sim import CpuBackend, SimConfig
from sparsetrav.core.sim.actuated import ActuatedRobot
from sparsetrav.hardware.pm01.deploy.messages import (
    CommandMode,
    JointCommand,
    LidarScan,
    RobotInfo,
    RobotMode,
    RobotState,
)
from sparsetrav.hardware.pm01.model.naming import IMU_SENSORS

E1R_MAX_RANGE_M = 30.0  # datasheet maximum range; beyond it the driver reports no return


@dataclass(frozen=True)
class SimRobotConfig:
    """The simulated robot and its world."""

    robot: str = "pm01"  # registered robot
    scene: str = "hanging"  # a built-in scene of the robot (standing, hanging)
    terrain: str | None = None  # optional registered terrain added to the scene (e.g. ladder)
    terrain_level: float = 0.0  # curriculum level passed to the terrain, in [0, 1]
    seed: int = 0  # terrain and lidar-noise seed
    lidar_sensor: str = "e1r-clean"  # registered lidar sensor (noise model)
    lidar_grid: Literal["decimated", "native"] = "decimated"  # frame a driver/bridge sends
    lidar_max_range_m: float = E1R_MAX_RANGE_M
    nthread: int = 1  # physics threads (one robot: one thread)
    damping_kd: float = 3.0  # the robot's own damping when its watchdog fires [N·m·s/rad]


class SimRobot:
    """One simulated robot. ``J`` joints in the robot spec's order.

    Attributes:
        mode: current :class:`RobotMode`.
        dt: physics step [s]; control_substeps: physics steps per policy tick.
        scene_mjcf: the world as MJCF text.
    """

    def __init__(self, config: SimRobotConfig | None = None,
                 registry: Registry | None = None) -> None:
        self.config = cfg = config or SimRobotConfig()
        registry = registry or get_registry()
        self.spec = robot = registry.get("robot", cfg.robot)
        world = self._build_world(registry)
        self.scene_mjcf = world.to_xml()
        model = world.compile()
        self.backend = CpuBackend(model, 1, SimConfig(nthread=cfg.nthread))
        actuation = robot.actuation()
        self.control_substeps = actuation.substeps
        self.dt = actuation.dt
        self.table = robot.joint_table()
        # substeps=1: one control_step call is one physics step (commands act at 200 Hz).
        self.pipeline = ActuationPipeline(dataclasses.replace(actuation, substeps=1),
                                          num_envs=1, joints=self.table)
        self.actuated = ActuatedRobot(self.backend, self.pipeline)
        self.joint_names = tuple(self.table.names)
        self._hold = (robot.joint_table(gains=robot.hold_gains) if robot.hold_gains
                      else self.table)
        layout = self.backend.layout
        self._imu = [layout.sensor_slice(n) for n in IMU_SENSORS]
        self._lidar_site = layout.site(robot.lidar_site)
        self.lidar = self._build_lidar(registry)
        self.targets = self.actuated.q.clone()
        self.reset()

    def reset(self) -> None:
        """Back to the scene's keyframe, held by the robot's own hold gains; a new frame."""
        self.actuated.reset(keyframe=self.spec.scene_keyframes[self.config.scene])
        self.backend.forward()  # sensors and site poses of the start state (the first frame)
        self.targets.copy_(self.actuated.q)
        self._gains: tuple[np.ndarray, np.ndarray] | None = None
        self._set_gains(self._hold.kp.numpy(), self._hold.kd.numpy())
        self.lidar.reset()
        self.mode = RobotMode.IDLE
        self.command_seq = 0
        self.state_seq = 0
        self.frame_id = 0
        self._next_frame_s = 0.0
        self._scan: LidarScan | None = None
        self._capture_if_due()

    # -- construction ----------------------------------------------------------------
    def _build_world(self, registry: Registry) -> mujoco.MjSpec:
        cfg = self.config
        if cfg.scene not in self.spec.scene_keyframes:
            raise ValueError(f"sim_robot.scene={cfg.scene!r}: robot {cfg.robot!r} has scenes "
                             f"{list(self.spec.scene_keyframes)}")
        spec = self.spec.build_scene(cfg.scene)
        if cfg.terrain is not None:
            terrain = registry.get("terrain", cfg.terrain).build()
            kwargs = ({"level": cfg.terrain_level}
                      if "level" in inspect.signature(terrain.build).parameters else {})
            terrain.build(SceneBuilder(spec), np.random.default_rng(cfg.seed), **kwargs)
        return spec

    def _build_lidar(self, registry: Registry):
        cfg = self.config
        sensor = registry.get("sensor", cfg.lidar_sensor)
        lidar_cfg = sensor.default_config()
        # A driver's frame: no policy gate (only the sensor's own maximum range), full
        # elevation range, native or decimated nodes; one frame per update() call.
        scan = dataclasses.replace(lidar_cfg.scan, keep_top_elevations=None,
                                   decimation=1 if cfg.lidar_grid == "native" else
                                   lidar_cfg.scan.decimation,
                                   range_gate=(0.0, cfg.lidar_max_range_m))
        lidar_cfg = dataclasses.replace(lidar_cfg, scan=scan, site=self.spec.lidar_site,
                                        control_rate=scan.refresh_rate)
        gen = torch.Generator().manual_seed(cfg.seed)
        return sensor.build(lidar_cfg)(self.backend, generator=gen)

    def info(self, state_rate_hz: float) -> RobotInfo:
        return RobotInfo(robot=self.config.robot, joint_names=self.joint_names,
                         lidar_grid=self.config.lidar_grid, state_rate_hz=state_rate_hz,
                         scene_mjcf=self.scene_mjcf)

    # -- commands --------------------------------------------------------------------
    def _set_gains(self, kp: np.ndarray, kd: np.ndarray) -> None:
        if self._gains is not None and all(np.array_equal(a, b) for a, b in
                                           zip(self._gains, (kp, kd), strict=True)):
            return  # unchanged (the usual case): skip re-deriving the PD coefficients
        self._gains = (kp.copy(), kd.copy())
        pd = self.pipeline.pd
        pd.set_parameter("kp_scale", torch.from_numpy(kp / self.table.kp.numpy()))
        pd.set_parameter("kd_scale", torch.from_numpy(kd / self.table.kd.numpy()))

    def apply(self, command: JointCommand) -> None:
        """Latch a command (a malformed or non-finite one is refused: damping, as a bridge must)."""
        j = len(self.joint_names)
        arrays = [np.asarray(a, dtype=np.float64) for a in (command.q_target, command.kp,
                                                              command.kd)]
        ok = all(a.shape == (j,) and np.isfinite(a).all() for a in arrays)
        ok = ok and (arrays[1] >= 0).all() and (arrays[2] >= 0).all()
        self.command_seq = command.seq
        if not ok:
            self.damp()
            return
        q_target, kp, kd = arrays
        if command.mode == CommandMode.PD:
            self._set_gains(kp, kd)
            self.targets[0] = torch.from_numpy(q_target)
            self.mode = RobotMode.TRACKING
        else:
            self.damp(kd)

    def damp(self, kd: np.ndarray | None = None) -> None:
        """Damping mode: kp 0, ``kd`` (default: the config's) on every joint."""
        j = len(self.joint_names)
        kd = np.full(j, self.config.damping_kd) if kd is None else kd
        self._set_gains(np.zeros(j), kd)
        self.targets.copy_(self.actuated.q)
        self.mode = RobotMode.DAMPING

    # -- time ------------------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return float(self.backend.time[0])

    def step(self) -> None:
        """One physics step through the actuation pipeline; a lidar frame when one is due."""
        self.actuated.control_step(self.targets)
        self._capture_if_due()

    def _capture_if_due(self) -> None:
        if self.time_s + 1e-9 < self._next_frame_s:
            return
        self._next_frame_s += 1.0 / self.lidar.config.refresh_rate
        frame = self.lidar.update().data[0].numpy()  # (H, W, 4), -1 = no return
        points = frame[..., :3].copy()
        points[frame[..., 3] < 0] = np.nan
        rot = self.backend.site_xmat[0, self._lidar_site].numpy().astype(np.float64)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, rot.reshape(9))
        self.frame_id += 1
        self._scan = LidarScan(self.frame_id, self._stamp(), points.astype(np.float32),
                               self.backend.site_xpos[0, self._lidar_site].numpy().copy(), quat)

    def _stamp(self) -> int:
        return round(self.time_s * 1e9)

    # -- outputs ---------------------------------------------------------------------
    def take_scan(self) -> LidarScan | None:
        """The newest lidar frame if it was not taken yet, else None."""
        scan, self._scan = self._scan, None
        return scan

    def state(self) -> RobotState:
        b = self.backend
        data = b.sensordata[0]
        quat, gyro, acc = (data[s].numpy().copy() for s in self._imu)
        self.state_seq += 1
        return RobotState(
            seq=self.state_seq, stamp_ns=self._stamp(),
            q=self.actuated.q[0].numpy().copy(), qd=self.actuated.qd[0].numpy().copy(),
            tau=self.pipeline.applied_torque[0].numpy().copy(),
            imu_quat=quat, imu_gyro=gyro, imu_acc=acc,
            base_pos=b.qpos[0, :3].numpy().copy(), base_quat=b.qpos[0, 3:7].numpy().copy(),
            voltage=float(self.pipeline.voltage[0]), current=float("nan"),
            mode=self.mode, command_seq=self.command_seq)
