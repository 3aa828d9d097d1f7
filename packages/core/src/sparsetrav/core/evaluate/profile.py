"""The sim-to-sim validation profile: physics, lidar and randomization unseen in training.

Training (``EnvConfig()`` defaults) vs validation (:class:`ValidationProfile` defaults):

====================  ===============================  ==================================
setting               training                         validation
====================  ===============================  ==================================
timestep, substeps    0.005 s × 4 (200 Hz)             0.002 s × 10 (500 Hz); same 50 Hz
integrator            implicitfast                     implicit
friction cone         pyramidal                        elliptic
solver iterations     50                               100
contact softness      geom solref timeconst 0.02 s     0.01 s (stiffer contacts)
lidar model           ``e1r`` (training noise)         ``e1r-validation`` (16 rays/pixel,
                                                       inverse-square fusion, edge dropout)
startup DR            friction (0.3, 2.0), mass        friction (0.25, 2.2), mass
                      ×(0.8, 1.2), torso +(-2, 5) kg,  ×(0.75, 1.25), torso +(-2.5, 6) kg,
                      PD ×(0.8, 1.2), armature and     PD ×(0.75, 1.25), armature and
                      joint friction ×(0.1, 2.0)       joint friction ×(0.1, 2.5)
reset DR              effort ×(0.8, 1.0), zero offset  effort ×(0.75, 1.0), zero offset
                      ±0.035 rad, k_sag ×(0.5, 1.5)    ±0.045 rad, k_sag ×(0.5, 1.7)
disturbances          torso wrench, velocity pushes    none (the table measures transfer
                                                       of the physics and sensor, not push
                                                       recovery; ``disturbances=True``
                                                       restores the training ones)
seed                  0                                10_000 + configuration index
====================  ===============================  ==================================

The control period (dt × substeps) must stay the policy's (0.02 s): the profile
refuses another one. The solref change is written into every env's per-env
model after construction (contacts combine the two geoms' solref).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Literal

from sparsetrav.core.env.curriculum import CurriculumConfig
from sparsetrav.core.env.randomization import (
    DisturbanceRandomization,
    DomainRandomizationConfig,
    ResetRandomization,
    StartupRandomization,
)
from sparsetrav.core.env.vec_env import EnvConfig
from sparsetrav.core.sim import SimConfig

HELD_OUT_STARTUP = StartupRandomization(
    friction=(0.25, 2.2), restitution=(0.0, 0.5), link_mass_scale=(0.75, 1.25),
    torso_mass_add=(-2.5, 6.0), pd_gain_scale=(0.75, 1.25), armature_scale=(0.1, 2.5),
    joint_friction_scale=(0.1, 2.5))
HELD_OUT_RESET = ResetRandomization(
    effort_scale=(0.75, 1.0), velocity_scale=(0.75, 1.0), motor_zero_offset=(-0.045, 0.045),
    k_sag_scale=(0.5, 1.7))
NO_DISTURBANCES = DisturbanceRandomization(torso_force=0.0, torso_torque=0.0,
                                           push_lin_vel=(0.0, 0.0, 0.0), push_ang_vel=0.0)


@dataclass(frozen=True)
class ValidationProfile:
    """See the module docstring for what differs from training and why."""

    dt: float = 0.002
    """Physics timestep [s]."""
    substeps: int = 10
    """Physics steps per control step; dt × substeps = the policy's 0.02 s."""
    integrator: Literal["implicitfast", "euler", "implicit", "rk4"] = "implicit"
    cone: Literal["pyramidal", "elliptic"] = "elliptic"
    iterations: int = 100
    contact_timeconst: float | None = 0.01
    """geom solref[0] of every geom [s] (None keeps the model's); keep >= 2 dt."""
    lidar_sensor: str = "e1r-validation"
    startup: StartupRandomization = field(default_factory=lambda: HELD_OUT_STARTUP)
    reset: ResetRandomization = field(default_factory=lambda: HELD_OUT_RESET)
    disturbances: bool = False
    """Keep the training disturbances (True) or none (False)."""
    randomization: bool = True
    """Apply the (held-out) domain randomization at all."""
    seed: int = 10_000
    nthread: int = 0
    """Simulation worker threads (0 = one per core)."""
    control_dt: float = 0.02
    """The policy's control period [s]; dt × substeps must equal it."""
    model_extension: str = ""
    """A ``sparsetrav sysid`` fitted.yaml applied to every evaluation env ("" = none)."""

    def __post_init__(self) -> None:
        if abs(self.dt * self.substeps - self.control_dt) > 1e-9:
            raise ValueError(f"ValidationProfile: dt × substeps = {self.dt * self.substeps} s "
                             f"but the policy runs at control_dt={self.control_dt} s; change "
                             "substeps with dt")
        if self.contact_timeconst is not None and self.contact_timeconst < 2 * self.dt:
            raise ValueError(f"ValidationProfile.contact_timeconst={self.contact_timeconst} s "
                             f"is below 2 × dt = {2 * self.dt} s, where MuJoCo contacts go "
                             "unstable; raise it or lower dt")

    def env_config(self, num_envs: int, seed_offset: int = 0) -> EnvConfig:
        sim = SimConfig(dt=self.dt, substeps=self.substeps, integrator=self.integrator,
                        cone=self.cone, iterations=self.iterations, nthread=self.nthread)
        dr = DomainRandomizationConfig(
            enabled=self.randomization, startup=self.startup, reset=self.reset,
            disturbances=DisturbanceRandomization() if self.disturbances else NO_DISTURBANCES)
        # Curriculum off = every env at level 1: the full task (goal distances, no balance
        # assist); each configuration fixes its own terrain parameters.
        return EnvConfig(num_envs=num_envs, seed=self.seed + seed_offset, sim=sim,
                         randomization=dr, curriculum=CurriculumConfig(enabled=False),
                         model_extension=self.model_extension)

    def task_changes(self) -> dict:
        """Task config fields the profile sets (the lidar model)."""
        return {"lidar_sensor": self.lidar_sensor}

    def apply_to(self, env) -> None:
        """Post-construction changes: contact softness in every env's model."""
        if self.contact_timeconst is not None:
            solref = env.backend.model_field("geom_solref")
            solref[:, :, 0] = self.contact_timeconst

    def summary(self) -> dict:
        return dataclasses.asdict(self)
