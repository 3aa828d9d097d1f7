"""The physics backend interface that tasks, sensors and the env runtime are written against.

A backend simulates ``num_envs`` copies of one compiled model. Its state and
outputs are torch tensors of shape ``(num_envs, ...)``; on the CPU backend they
are zero-copy views of the simulator's own arrays, so reading is free and
writing to the input views (``qpos``, ``qvel``, ``ctrl``, ``qfrc_applied``,
``xfrc_applied``, ``mocap_pos``) changes the simulation.

Output views (``xpos``, ``sensordata``, ...) must not be written. After
:meth:`SimBackend.step` (with ``refresh``), position- and velocity-dependent outputs describe the
new state; acceleration-dependent ones (contact forces, accelerometer) are those
of the last substep's solve. After :meth:`SimBackend.forward` all are current.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import torch

from sparsetrav.core.sim.layout import ModelLayout

EnvIds = torch.Tensor | Sequence[int] | None  # None: every env


@dataclass(frozen=True)
class SimConfig:
    """Physics settings shared by every backend."""

    backend: Literal["cpu", "warp"] = "cpu"  # warp: MuJoCo Warp (pip extra sparsetrav-core[warp])
    dt: float = 0.005  # physics timestep [s]; 200 Hz (our choice: the paper gives no rate)
    substeps: int = 4  # physics steps per 50 Hz control step
    nthread: int = 0  # worker threads; 0 = one per CPU core
    integrator: Literal["implicitfast", "euler", "implicit", "rk4"] = "implicitfast"
    cone: Literal["pyramidal", "elliptic"] = "pyramidal"
    iterations: int = 50  # constraint solver iterations
    device: str = "cpu"  # torch device of the state views; warp: its device too (cpu, cuda:0)
    # Warp only: contacts / constraint rows allocated per world (0 = mujoco_warp's
    # estimate from the model), and CUDA-graph capture of step() on CUDA devices.
    nconmax: int = 0
    njmax: int = 0
    cuda_graph: bool = True
    # A state with any |qvel| above this [rad/s or m/s] is diverged physics, like a
    # non-finite one: the PM-01's joints are limited to 26-35 rad/s, so 200 is far beyond
    # anything the robot does. A blown-up env can stay finite at absurd velocities, whose
    # limit penalties (-8e5 per second) swamp an iteration's rewards; such a step is
    # ended and its reward dropped (vec_env).
    max_qvel: float = 200.0

    def __post_init__(self) -> None:
        if not self.max_qvel > 0:
            raise ValueError(f"sim.max_qvel={self.max_qvel}: must be > 0 (rad/s or m/s above "
                             "which the physics counts as diverged)")
        if self.dt <= 0:
            raise ValueError(f"sim.dt={self.dt}: the timestep must be positive (seconds)")
        if self.substeps < 1:
            raise ValueError(f"sim.substeps={self.substeps}: need at least 1 physics step")
        if self.nthread < 0:
            raise ValueError(f"sim.nthread={self.nthread}: use 0 for one thread per core")
        if self.nconmax < 0 or self.njmax < 0:
            raise ValueError(f"sim.nconmax={self.nconmax}, sim.njmax={self.njmax}: "
                             "use 0 for mujoco_warp's estimate")

    @property
    def control_dt(self) -> float:
        """Seconds per control step (0.02 s = 50 Hz by default)."""
        return self.dt * self.substeps


class SimBackend(abc.ABC):
    """Batched physics for ``num_envs`` environments."""

    layout: ModelLayout
    num_envs: int
    device: torch.device

    # -- state and inputs (writable) ------------------------------------------
    qpos: torch.Tensor  # (N, nq) generalized positions
    qvel: torch.Tensor  # (N, nv) generalized velocities
    ctrl: torch.Tensor  # (N, nu) actuator inputs (joint torques for motor actuators) [N·m]
    qfrc_applied: torch.Tensor  # (N, nv) applied generalized forces
    xfrc_applied: torch.Tensor  # (N, nbody, 6) applied Cartesian force/torque, world frame

    def _ids(self, env_ids: EnvIds) -> np.ndarray | None:
        """``env_ids`` as a checked int64 array (None: every env)."""
        if env_ids is None:
            return None
        if isinstance(env_ids, torch.Tensor):
            env_ids = env_ids.detach().cpu().numpy()
        ids = np.asarray(env_ids, dtype=np.int64).reshape(-1)
        if ids.size and (ids.min() < 0 or ids.max() >= self.num_envs):
            raise IndexError(f"env_ids out of range [0, {self.num_envs}): {ids.min()}..{ids.max()}")
        return ids

    # -- outputs (read-only) ---------------------------------------------------
    @abc.abstractmethod
    def _output(self, name: str) -> torch.Tensor:
        """The (N, ...) view of output ``name`` (bound and cached on first use)."""

    @property
    def xpos(self) -> torch.Tensor:
        """(N, nbody, 3) body frame positions, world [m]."""
        return self._output("xpos")

    @property
    def xquat(self) -> torch.Tensor:
        """(N, nbody, 4) body orientations, world, (w, x, y, z)."""
        return self._output("xquat")

    @property
    def site_xpos(self) -> torch.Tensor:
        """(N, nsite, 3) site positions, world [m]."""
        return self._output("site_xpos")

    @property
    def site_xmat(self) -> torch.Tensor:
        """(N, nsite, 9) site orientations, world, row-major 3×3."""
        return self._output("site_xmat")

    @property
    def sensordata(self) -> torch.Tensor:
        """(N, nsensordata) sensor outputs; slice with ``layout.sensor_slice(name)``."""
        return self._output("sensordata")

    @property
    def time(self) -> torch.Tensor:
        """(N,) simulation time of each env [s]."""
        return self._output("time")

    # -- stepping ----------------------------------------------------------------
    @abc.abstractmethod
    def step(self, nstep: int = 1, refresh: bool = True) -> None:
        """Advance every env by ``nstep`` physics steps with the current inputs.

        With ``refresh=False`` the outputs are left as ``mj_step`` leaves them
        (describing the state before the last substep): cheaper for the inner
        substeps of a control step, whose torques need only qpos and qvel.
        """

    @abc.abstractmethod
    def forward(self, env_ids: EnvIds = None) -> None:
        """Recompute outputs from the current state (after writing qpos/qvel)."""

    @abc.abstractmethod
    def reset(self, env_ids: EnvIds = None, keyframe: int | str | None = None) -> None:
        """Reset envs to the model defaults or a keyframe, clearing inputs and time."""

    @abc.abstractmethod
    def failed_envs(self) -> torch.Tensor:
        """(k,) long: envs whose physics failed since the previous call (diverged; the
        env runtime ends their episodes as ``diverged`` and resets them)."""

    # -- per-env model fields (domain randomization, terrain variants) -----------
    @abc.abstractmethod
    def model_field(self, name: str) -> torch.Tensor:
        """(N, ...) writable per-env values of a model field (e.g. ``body_mass``).

        The first call gives the field per-env storage initialised from the
        model. After writing fields that derived constants depend on (masses,
        inertias, ``opt.*``), call :meth:`set_const`.
        """

    @abc.abstractmethod
    def set_const(self, env_ids: EnvIds = None) -> None:
        """Recompute derived constants (e.g. mass matrix inputs) after editing fields."""

    def set_geoms(self, env_ids: EnvIds, geom_ids: Sequence[int] | torch.Tensor,
                  pos: torch.Tensor | None = None, quat: torch.Tensor | None = None,
                  size: torch.Tensor | None = None) -> None:
        """Move/resize geoms per env (terrain variants) and refresh their bounds.

        ``pos`` (n, G, 3) [m], ``quat`` (n, G, 4) (w, x, y, z), ``size`` (n, G, 3)
        in MuJoCo's per-type size convention, for the n selected envs and G geoms;
        geoms are in their body's frame (world frame for world geoms). The
        bounding spheres/boxes the broad phase uses are recomputed.
        """
        ids = slice(None) if env_ids is None else torch.as_tensor(env_ids, dtype=torch.long)
        geoms = torch.as_tensor(geom_ids, dtype=torch.long)
        for name, value in (("geom_pos", pos), ("geom_quat", quat), ("geom_size", size)):
            if value is None:
                continue
            field = self.model_field(name)
            rows = field[ids]
            rows[:, geoms] = value.to(field.dtype)
            field[ids] = rows
        self.set_const(env_ids)

    def set_state(self, env_ids: EnvIds, qpos: torch.Tensor | None = None,
                  qvel: torch.Tensor | None = None) -> None:
        """Write (n, nq) positions and/or (n, nv) velocities of the selected envs, then
        recompute their outputs."""
        ids = slice(None) if env_ids is None else torch.as_tensor(env_ids, dtype=torch.long)
        if qpos is not None:
            self.qpos[ids] = qpos.to(self.qpos.dtype)
        if qvel is not None:
            self.qvel[ids] = qvel.to(self.qvel.dtype)
        self.forward(env_ids)

    # -- snapshots (exact resume) ------------------------------------------------
    @abc.abstractmethod
    def state_dict(self) -> dict[str, dict[str, torch.Tensor]]:
        """Everything the next step depends on, copied: ``{"state": ..., "model": ...,
        "outputs": ...}``, each a name → (N, ...) tensor map.

        ``state``: the integration state rows (positions, velocities, activations,
        warm starts, controls, applied forces, time ...); ``model``: the per-env
        model fields written so far (randomization, terrain variants); ``outputs``:
        the bound outputs as the last step left them (contact forces are those of
        the last substep, which a fresh forward pass would not reproduce).
        """

    @abc.abstractmethod
    def load_state_dict(self, state: dict[str, dict[str, torch.Tensor]]) -> None:
        """Restore a :meth:`state_dict` taken from a backend built the same way."""

    # -- sensing -----------------------------------------------------------------
    @abc.abstractmethod
    def ray(self, origins: torch.Tensor, directions: torch.Tensor,
            geomgroup: Sequence[int] | None = None, include_static: bool = True,
            exclude_body: int = -1, env_ids: EnvIds = None) -> tuple[torch.Tensor, torch.Tensor]:
        """Cast rays; return (dist (n, R), geom id (n, R)), −1 for a miss.

        ``origins``/``directions``: (n, R, 3) world frame, n = number of envs
        selected (all by default); ``origins`` may be (n, 1, 3) (one origin per
        env, broadcast over its rays, no copy); directions need not be unit
        length, distance is in units of their length. ``geomgroup``: six 0/1 flags selecting geom
        groups, None for all.
        """
