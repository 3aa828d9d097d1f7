"""The paper's domain-randomization table as events on the backend and the actuation pipeline.

Scopes (paper, table "Domain randomization"):

- startup (once per env, at construction): friction, restitution, link masses,
  torso mass, CoM offsets, PD gains, joint armature and friction;
- reset (every episode): actuator effort/velocity limits, torque scale and
  bias, motor zero offset, battery sag k_sag;
- interval: torso force/torque (at reset and every 0–20 s), velocity pushes
  (every 0–5 s);
- initial state: base pose, base velocity, joint offsets (applied by the task,
  which knows which components its start state may move, see
  :func:`perturb_initial_state`).

Restitution: MuJoCo contacts have no restitution coefficient; a contact is a
damped spring whose damping ratio ζ sets the bounce. A coefficient e maps to
ζ = −ln e / √(π² + ln² e) (the restitution of a linear damped oscillator),
so e = 0 is ζ = 1 (MuJoCo's default, critically damped) and e = 0.5 is ζ ≈ 0.215.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch

Range = tuple[float, float]


@dataclass(frozen=True)
class StartupRandomization:
    friction: Range = (0.3, 2.0)  # sliding friction coefficient, every geom
    restitution: Range = (0.0, 0.5)  # coefficient of restitution, every geom
    link_mass_scale: Range = (0.8, 1.2)  # every link
    torso_mass_add: Range = (-2.0, 5.0)  # [kg] on the torso body
    link_com_offset: float = 0.01  # [m] ± per axis, every link
    torso_com_offset: float = 0.05  # [m] ± per axis, torso
    pd_gain_scale: Range = (0.8, 1.2)
    armature_scale: Range = (0.1, 2.0)
    joint_friction_scale: Range = (0.1, 2.0)


@dataclass(frozen=True)
class ResetRandomization:
    effort_scale: Range = (0.8, 1.0)
    velocity_scale: Range = (0.8, 1.0)
    torque_scale: Range = (0.95, 1.05)
    torque_bias: Range = (-1.0, 1.0)  # [N·m]
    motor_zero_offset: Range = (-0.035, 0.035)  # [rad]
    k_sag_scale: Range = (0.5, 1.5)


@dataclass(frozen=True)
class DisturbanceRandomization:
    torso_force: float = 25.0  # [N] ± per axis
    torso_torque: float = 10.0  # [N·m] ± per axis
    force_interval_s: Range = (0.0, 20.0)  # new torso wrench after U(interval) seconds
    push_lin_vel: tuple[float, float, float] = (0.5, 0.5, 0.25)  # [m/s] ± x, y, z
    push_ang_vel: float = 0.5  # [rad/s] ± per axis
    push_interval_s: Range = (0.0, 5.0)


@dataclass(frozen=True)
class InitialStateRandomization:
    base_position: float = 0.5  # [m] ± (the task chooses which axes)
    base_lin_vel: float = 0.2  # [m/s] ±
    base_ang_vel: float = 0.5  # [rad/s] ±
    joint_position: float = 0.2  # [rad] ±
    joint_velocity: float = 0.5  # [rad/s] ±


@dataclass(frozen=True)
class DomainRandomizationConfig:
    enabled: bool = True
    startup: StartupRandomization = field(default_factory=StartupRandomization)
    reset: ResetRandomization = field(default_factory=ResetRandomization)
    disturbances: DisturbanceRandomization = field(default_factory=DisturbanceRandomization)
    initial_state: InitialStateRandomization = field(default_factory=InitialStateRandomization)


def restitution_to_damping_ratio(e: torch.Tensor) -> torch.Tensor:
    """Damping ratio ζ of a linear contact spring that bounces back with coefficient e."""
    e = e.clamp(1e-9, 1.0)
    log_e = torch.log(e)
    return -log_e / torch.sqrt(math.pi**2 + log_e**2)


def _uniform(shape, rng: Range, gen: torch.Generator, dtype=torch.float64) -> torch.Tensor:
    low, high = rng
    return low + (high - low) * torch.rand(shape, generator=gen, dtype=dtype)


def apply_startup(backend, pipeline, cfg: StartupRandomization, robot_bodies: torch.Tensor,
                  torso_body: int, gen: torch.Generator) -> None:
    """Randomize per-env physics once; ``robot_bodies`` are the robot's link body ids."""
    n = backend.num_envs
    friction = backend.model_field("geom_friction")
    friction[:, :, 0] = _uniform(friction.shape[:2], cfg.friction, gen)
    solref = backend.model_field("geom_solref")
    solref[:, :, 1] = restitution_to_damping_ratio(_uniform(solref.shape[:2], cfg.restitution, gen))
    mass = backend.model_field("body_mass")
    ipos = backend.model_field("body_ipos")
    inertia = backend.model_field("body_inertia")
    scale = _uniform((n, len(robot_bodies)), cfg.link_mass_scale, gen)
    # Scaling a link's mass scales its inertia with it (same shape, denser material).
    mass[:, robot_bodies] *= scale
    inertia[:, robot_bodies] *= scale[..., None]
    ipos[:, robot_bodies] += _uniform((n, len(robot_bodies), 3),
                                      (-cfg.link_com_offset, cfg.link_com_offset), gen)
    added = _uniform((n,), cfg.torso_mass_add, gen)
    base_mass = mass[:, torso_body].clone()
    new_mass = (base_mass + added).clamp(min=0.1 * base_mass)
    inertia[:, torso_body] *= (new_mass / base_mass)[:, None]
    mass[:, torso_body] = new_mass
    ipos[:, torso_body] += _uniform((n, 3), (-cfg.torso_com_offset, cfg.torso_com_offset), gen)
    backend.model_field("dof_armature")[:] *= _uniform(backend.model_field("dof_armature").shape,
                                                       cfg.armature_scale, gen)
    frictionloss = backend.model_field("dof_frictionloss")
    frictionloss[:] *= _uniform(frictionloss.shape, cfg.joint_friction_scale, gen)
    backend.set_const()
    pd = pipeline.models["pd"]
    # Ranges are about the params' nominal (1 by default; a sysid model extension moves it).
    kp, kd = pd.params.kp_scale, pd.params.kd_scale
    pd.randomize_uniform("kp_scale", *(kp * v for v in cfg.pd_gain_scale), generator=gen)
    pd.randomize_uniform("kd_scale", *(kd * v for v in cfg.pd_gain_scale), generator=gen)


def apply_reset_actuation(pipeline, cfg: ResetRandomization, env_ids: torch.Tensor,
                          gen: torch.Generator) -> None:
    """Draw the actuation errors of new episodes."""
    motor, offsets = pipeline.models["dc_motor"], pipeline.models["actuator_offsets"]
    motor.randomize_uniform("effort_scale", *cfg.effort_scale, env_ids=env_ids, generator=gen)
    motor.randomize_uniform("velocity_scale", *cfg.velocity_scale, env_ids=env_ids, generator=gen)
    # Ranges are about the params' nominal (neutral by default, where this is exact; a sysid
    # model extension moves the nominal and the draws follow it).
    nominal, battery = offsets.params, pipeline.models["battery_sag"]
    offsets.randomize_uniform("torque_scale", *(nominal.torque_scale * v for v in cfg.torque_scale),
                              env_ids=env_ids, generator=gen)
    offsets.randomize_uniform("torque_bias", *(nominal.torque_bias + v for v in cfg.torque_bias),
                              env_ids=env_ids, generator=gen)
    offsets.randomize_uniform("zero_offset",
                              *(nominal.zero_offset + v for v in cfg.motor_zero_offset),
                              env_ids=env_ids, generator=gen)
    battery.randomize_uniform("k_sag_scale",
                              *(battery.params.k_sag_scale * v for v in cfg.k_sag_scale),
                              env_ids=env_ids, generator=gen)


def perturb_initial_state(qpos: torch.Tensor, qvel: torch.Tensor, cfg: InitialStateRandomization,
                          gen: torch.Generator, base_axes: tuple[bool, bool, bool] = (True, True,
                                                                                      False),
                          joints: bool = True,
                          position_scale: torch.Tensor | None = None) -> None:
    """In place: offset a floating-base robot's (n, 7 + J) qpos and (n, 6 + J) qvel.

    ``position_scale`` (n,), optional: per-env factor on the base-position range (a task's
    start-spread curriculum); the other draws keep their full ranges.
    """
    n = qpos.shape[0]
    axes = torch.tensor(base_axes, dtype=qpos.dtype)
    if position_scale is not None:
        axes = axes * position_scale.to(qpos.dtype)[:, None]
    qpos[:, :3] += _uniform((n, 3), (-cfg.base_position, cfg.base_position), gen) * axes
    qvel[:, :3] += _uniform((n, 3), (-cfg.base_lin_vel, cfg.base_lin_vel), gen)
    qvel[:, 3:6] += _uniform((n, 3), (-cfg.base_ang_vel, cfg.base_ang_vel), gen)
    if joints:
        qpos[:, 7:] += _uniform(qpos[:, 7:].shape, (-cfg.joint_position, cfg.joint_position), gen)
        qvel[:, 6:] += _uniform(qvel[:, 6:].shape, (-cfg.joint_velocity, cfg.joint_velocity), gen)


class Disturbances:
    """Interval torso wrenches and velocity pushes, each env on its own timer."""

    def __init__(self, cfg: DisturbanceRandomization, num_envs: int, torso_body: int,
                 gen: torch.Generator) -> None:
        self.cfg, self.torso, self.gen = cfg, torso_body, gen
        self.force_timer = torch.zeros(num_envs, dtype=torch.float64)
        self.push_timer = torch.zeros(num_envs, dtype=torch.float64)
        self.wrench = torch.zeros(num_envs, 6, dtype=torch.float64)

    def reset(self, backend, env_ids: torch.Tensor) -> None:
        self._new_wrench(env_ids)
        self.push_timer[env_ids] = _uniform((len(env_ids),), self.cfg.push_interval_s, self.gen)
        backend.xfrc_applied[env_ids, self.torso] = self.wrench[env_ids]

    def _new_wrench(self, env_ids: torch.Tensor) -> None:
        c = self.cfg
        n = len(env_ids)
        self.wrench[env_ids, :3] = _uniform((n, 3), (-c.torso_force, c.torso_force), self.gen)
        self.wrench[env_ids, 3:] = _uniform((n, 3), (-c.torso_torque, c.torso_torque), self.gen)
        self.force_timer[env_ids] = _uniform((n,), c.force_interval_s, self.gen)

    def step(self, backend, dt: float) -> None:
        """Advance the timers by ``dt`` [s]; apply what fell due."""
        self.force_timer -= dt
        due = torch.nonzero(self.force_timer <= 0).flatten()
        if len(due):
            self._new_wrench(due)
            backend.xfrc_applied[due, self.torso] = self.wrench[due]
        self.push_timer -= dt
        due = torch.nonzero(self.push_timer <= 0).flatten()
        if len(due):
            c = self.cfg
            lin = torch.tensor(c.push_lin_vel, dtype=torch.float64)
            push = torch.cat([(2 * torch.rand(len(due), 3, generator=self.gen, dtype=torch.float64)
                               - 1) * lin,
                              _uniform((len(due), 3), (-c.push_ang_vel, c.push_ang_vel),
                                       self.gen)], dim=1)
            backend.qvel[due, :6] += push
            self.push_timer[due] = _uniform((len(due),), c.push_interval_s, self.gen)
