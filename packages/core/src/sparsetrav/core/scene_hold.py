"""Hold a robot in one of its built-in scenes under PD, through the full actuation pipeline.

This is the smallest closed loop the project runs end to end: the robot's
scene (optionally with a terrain plugin's world added), the batched CPU
backend, and the actuation pipeline (PD → DC-motor envelope × ν_{t-1} → effort
clip; battery and thermal stepped at the physics rate), holding the scene's
keyframe pose. The trace it records is what ``sparsetrav render`` draws and
what the demo checks.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import torch

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.config import ConfigError
from sparsetrav.core.config.sections import apply_own, check_section, route
from sparsetrav.core.plugins import Registry, RobotSpec, get_registry
from sparsetrav.core.progress import progress as progress_bar
from sparsetrav.core.scene import SceneBuilder
from sparsetrav.core.sim import CpuBackend, SimConfig
from sparsetrav.core.sim.actuated import ActuatedRobot


@dataclass(frozen=True)
class HoldConfig:
    """What to hold, where, and for how long."""

    robot: str = "pm01"  # registered robot name
    scene: str = "standing"  # one of the robot's built-in scenes
    terrain: str | None = None  # optional registered terrain added to the scene
    terrain_level: float = 0.0  # curriculum level passed to the terrain, in [0, 1]
    seconds: float = 5.0  # hold duration [s]
    num_envs: int = 1  # parallel copies (env 0 is recorded for rendering)
    seed: int = 0  # terrain sampling seed
    sim: SimConfig = field(default_factory=SimConfig)
    model_extension: str = ""  # a sysid fitted.yaml applied to model and actuation ("" = none)

    def __post_init__(self) -> None:
        if self.seconds <= 0:
            raise ValueError(f"seconds={self.seconds}: the hold must last more than 0 s")
        if self.num_envs < 1:
            raise ValueError(f"num_envs={self.num_envs}: need at least one environment")
        if not 0.0 <= self.terrain_level <= 1.0:
            raise ValueError(f"terrain_level={self.terrain_level}: must lie in [0, 1]")


def apply_hold_overrides(cfg: HoldConfig, overrides: Iterable[str]) -> HoldConfig:
    """``--set`` of ``sparsetrav render``: ``env.sim.*`` sets the simulator, as it does for
    every env; any other key is a HoldConfig field (``terrain_level=0.5``)."""
    own, routed = route(overrides, ("env",))
    cfg = apply_own(cfg, own, {"env.sim": cfg.sim})
    not_sim = [o for o in routed["env"] if not o.startswith("sim.")]
    if not_sim:
        raise ConfigError("env." + not_sim[0].partition("=")[0].strip(),
                          "render holds a scene without an env: only env.sim.* applies",
                          expected="env.sim.<SimConfig key>")
    sim = check_section(cfg.sim, [o.removeprefix("sim.") for o in routed["env"]], "env.sim")
    return dataclasses.replace(cfg, sim=sim)


@dataclass
class HoldTrace:
    """Per control step records; ``N`` envs, ``T`` control steps."""

    time: np.ndarray  # (T,) [s]
    qpos: np.ndarray  # (T, nq) env 0, for rendering
    base_height: np.ndarray  # (T, N) floating-base z [m]
    base_tilt: np.ndarray  # (T, N) angle of the base z axis from vertical [rad]
    voltage: np.ndarray  # (T, N) battery terminal voltage [V]
    thermal_max: np.ndarray  # (T, N) hottest thermal integrator [0, 1]
    torque_sum: np.ndarray  # (T, N) Σ_j |τ_j| of the last substep [N·m]
    contact_force: dict[str, np.ndarray]  # limb -> (T, N) |net contact force| [N]
    terrain_info: object | None = None

    def summary(self) -> dict:
        """Scalars a person (or a test) checks first; env 0 unless stated."""
        out = {
            "seconds": float(self.time[-1]),
            "base_height_start_m": float(self.base_height[0, 0]),
            "base_height_end_m": float(self.base_height[-1, 0]),
            "base_height_min_m": float(self.base_height[:, 0].min()),
            "base_tilt_max_deg": float(np.degrees(self.base_tilt[:, 0].max())),
            "voltage_min_V": float(self.voltage.min()),
            "voltage_end_V": float(self.voltage[-1, 0]),
            "thermal_max": float(self.thermal_max.max()),
            "torque_sum_mean_Nm": float(self.torque_sum[:, 0].mean()),
        }
        for limb, force in self.contact_force.items():
            out[f"contact_{limb}_in_contact_fraction"] = float((force[:, 0] > 1.0).mean())
            out[f"contact_{limb}_force_end_N"] = float(force[-1, 0])
        return out


def build_scene_model(robot: RobotSpec, cfg: HoldConfig, registry: Registry):
    """Compile the robot's scene, with the terrain (if any) added through the scene builder."""
    if cfg.scene not in robot.scene_keyframes:
        raise ValueError(f"scene={cfg.scene!r}: robot {robot.name!r} has scenes "
                         f"{list(robot.scene_keyframes)}")
    spec = robot.build_scene(cfg.scene)
    info = None
    if cfg.terrain is not None:
        terrain = registry.get("terrain", cfg.terrain).build()
        scene = SceneBuilder(spec)
        rng = np.random.default_rng(cfg.seed)
        # Terrains without a curriculum take no level.
        takes_level = "level" in inspect.signature(terrain.build).parameters
        kwargs = {"level": cfg.terrain_level} if takes_level else {}
        info = terrain.build(scene, rng, **kwargs)
    return spec.compile(), info


def _tilt(xquat: torch.Tensor) -> torch.Tensor:
    # Angle between the body z axis and world z: cos = 1 - 2(x² + y²) for q = (w, x, y, z).
    cos = 1.0 - 2.0 * (xquat[..., 1] ** 2 + xquat[..., 2] ** 2)
    return torch.arccos(cos.clamp(-1.0, 1.0))


def hold_scene(cfg: HoldConfig, registry: Registry | None = None,
               progress: bool = True) -> tuple[object, HoldTrace]:
    """Run the hold and return (compiled model, trace)."""
    registry = registry or get_registry()
    robot: RobotSpec = registry.get("robot", cfg.robot)
    model, info = build_scene_model(robot, cfg, registry)
    from sparsetrav.core.sysid.extension import load_extension

    extension = load_extension(cfg.model_extension, registry)
    extension.apply_model(model, robot.joint_names)
    backend = CpuBackend(model, cfg.num_envs, cfg.sim)
    gains = {} if robot.hold_gains is None else {"gains": robot.hold_gains}
    pipeline = ActuationPipeline(extension.apply_actuation(robot.actuation()),
                                 num_envs=cfg.num_envs, joints=robot.joint_table(**gains))
    actuated = ActuatedRobot(backend, pipeline)
    actuated.reset(keyframe=robot.scene_keyframes[cfg.scene])
    targets = actuated.q.clone()  # hold the keyframe pose

    layout = backend.layout
    base = layout.floating_base_body()
    sensors = {limb: layout.sensor_slice(name) for limb, name in robot.contact_sensors.items()}
    steps = max(1, round(cfg.seconds / cfg.sim.control_dt))
    rec: dict[str, list] = {k: [] for k in ("time", "qpos", "height", "tilt", "v", "th", "tau")}
    forces: dict[str, list] = {limb: [] for limb in sensors}
    bar = progress_bar(range(steps), desc=f"{cfg.robot}/{cfg.scene}", unit="step",
                       disable=not progress, leave=False)
    for _ in bar:
        actuated.control_step(targets)
        rec["time"].append(backend.time[0].item())
        rec["qpos"].append(backend.qpos[0].numpy().copy())
        rec["height"].append(backend.xpos[:, base, 2].numpy().copy())
        rec["tilt"].append(_tilt(backend.xquat[:, base]).numpy())
        rec["v"].append(pipeline.voltage.numpy().copy())
        rec["th"].append(pipeline.thermal.max(dim=1).values.numpy())
        rec["tau"].append(pipeline.abs_torque.sum(dim=1).numpy())
        data = backend.sensordata
        for limb, sl in sensors.items():
            forces[limb].append(torch.linalg.norm(data[:, sl][:, 1:4], dim=1).numpy())
    trace = HoldTrace(
        time=np.asarray(rec["time"]), qpos=np.stack(rec["qpos"]),
        base_height=np.stack(rec["height"]), base_tilt=np.stack(rec["tilt"]),
        voltage=np.stack(rec["v"]), thermal_max=np.stack(rec["th"]),
        torque_sum=np.stack(rec["tau"]),
        contact_force={k: np.stack(v) for k, v in forces.items()}, terrain_info=info,
    )
    return model, trace
