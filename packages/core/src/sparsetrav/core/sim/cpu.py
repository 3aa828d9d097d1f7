"""The CPU backend: ``mujoco.batch.Batch``, one worker thread per core, torch views of its arrays.

Each env is an independent simulation stepped by MuJoCo's own thread pool, so
results do not depend on the number of threads (tested bit for bit).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence

import mujoco
import mujoco.batch
import numpy as np
import torch

from sparsetrav.core.sim.backend import EnvIds, SimBackend, SimConfig
from sparsetrav.core.sim.layout import ModelLayout

_INTEGRATORS = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
}
_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


def apply_sim_config(model: mujoco.MjModel, cfg: SimConfig) -> mujoco.MjModel:
    """Write the physics settings of ``cfg`` into ``model`` (in place) and return it."""
    model.opt.timestep = cfg.dt
    model.opt.integrator = _INTEGRATORS[cfg.integrator]
    model.opt.cone = _CONES[cfg.cone]
    model.opt.iterations = cfg.iterations
    return model


def _view(array: np.ndarray, device: torch.device) -> torch.Tensor:
    if device.type != "cpu":
        raise ValueError(f"sim.device={device}: the CPU backend keeps state on the CPU; "
                         "GPU devices need sim.backend=warp (--set env.sim.backend=warp)")
    with warnings.catch_warnings():
        # Output arrays are read-only by contract; torch warns that it cannot mark them so.
        warnings.simplefilter("ignore", UserWarning)
        return torch.from_numpy(array)


# MuJoCo's warnings whose check resets the MjData (mj_checkPos/Vel/Acc).
_RESET_WARNINGS = [int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADQVEL),
                   int(mujoco.mjtWarning.mjWARN_BADQACC)]
# Writable MjData rows of a non-persistent batch: together the full integration
# state (mjSTATE_INTEGRATION) a step starts from.
STATE_FIELDS = ("time", "qpos", "qvel", "act", "qacc_warmstart", "ctrl", "qfrc_applied",
                "xfrc_applied", "mocap_pos", "mocap_quat", "eq_active", "userdata",
                "plugin_state", "history", "plastic")


class CpuBackend(SimBackend):
    """``num_envs`` copies of ``model`` on ``mujoco.batch.Batch``."""

    def __init__(self, model: mujoco.MjModel, num_envs: int, cfg: SimConfig | None = None) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs={num_envs}: need at least one environment")
        self.cfg = cfg or SimConfig()
        self.model = apply_sim_config(model, self.cfg)
        self.layout = ModelLayout.from_model(self.model)
        self.num_envs = num_envs
        self.device = torch.device(self.cfg.device)
        nthread = self.cfg.nthread or (os.cpu_count() or 1)
        # Non-persistent: per-call cost is lowest this way (measured: 40 single-substep
        # calls cost the same as one 40-substep call), and state rows carry everything
        # a step needs, warm starts included.
        self._batch = mujoco.batch.Batch(self.model, num_envs, nthread, persistent=False)
        b = self._batch
        self.qpos = _view(b.bind("qpos"), self.device)
        self.qvel = _view(b.bind("qvel"), self.device)
        self.ctrl = _view(b.bind("ctrl"), self.device)
        self.qfrc_applied = _view(b.bind("qfrc_applied"), self.device)
        self.xfrc_applied = _view(b.bind("xfrc_applied"), self.device)
        # A non-persistent batch copies bound outputs out after each call, so the
        # outputs every task reads are bound up front; others bind on first use.
        self._outputs: dict[str, torch.Tensor] = {
            name: _view(b.bind(name), self.device)
            for name in ("xpos", "xquat", "site_xpos", "site_xmat", "sensordata", "time")}
        self._fields: dict[str, torch.Tensor] = {}
        self._all = np.arange(num_envs)
        self._reset_warnings = np.zeros(num_envs, dtype=np.int64)
        self.reset()

    @property
    def nthread(self) -> int:
        return self._batch.nthread

    def _output(self, name: str) -> torch.Tensor:
        if name not in self._outputs:
            self._outputs[name] = _view(self._batch.bind(name), self.device)
            self._batch.forward()  # fill the newly bound field for the current state
        return self._outputs[name]

    def output(self, name: str) -> torch.Tensor:
        """Any other MjData output field, (N, ...); see ``mujoco.batch.DATA_FIELDS``."""
        if name not in mujoco.batch.DATA_FIELDS:
            raise KeyError(f"{name!r} is not a batch data field; see mujoco.batch.DATA_FIELDS")
        return self._output(name)

    def failed_envs(self) -> torch.Tensor:
        """Envs whose last call failed, or whose state MuJoCo reset since the previous
        call. MuJoCo answers a bad qpos, qvel or qacc by resetting that MjData to the
        model's defaults and counting a warning, with status 0: a blown-up env would go
        on from the default pose at the origin (for the ladder tasks, inside the ladder)."""
        counts = self._batch.warning[:, _RESET_WARNINGS, 1].sum(axis=1)
        rose = counts > self._reset_warnings
        self._reset_warnings = counts.copy()
        failed = (np.asarray(self._batch.status) != 0) | rose
        return torch.from_numpy(np.flatnonzero(failed))

    def step(self, nstep: int = 1, refresh: bool = True) -> None:
        if refresh:
            # Position/velocity outputs at the new state. Acceleration-stage outputs
            # (contact forces, accelerometer) are those solved in the last substep.
            self._batch.step(nstep=nstep, stage=mujoco.mjtStage.mjSTAGE_VEL)
        else:
            self._batch.step(nstep=nstep)

    def forward(self, env_ids: EnvIds = None) -> None:
        self._batch.forward(self._ids(env_ids))

    def reset(self, env_ids: EnvIds = None, keyframe: int | str | None = None) -> None:
        ids = self._ids(env_ids)
        if keyframe is None:
            key = -1
        elif isinstance(keyframe, str):
            key = self.layout.keyframe(keyframe)
        else:
            key = int(keyframe)
        self._batch.reset(ids, keyframe=key)

    def model_field(self, name: str) -> torch.Tensor:
        if name not in self._fields:
            if name not in mujoco.batch.MODEL_FIELDS:
                raise KeyError(f"{name!r} is not a per-env model field; "
                               "see mujoco.batch.MODEL_FIELDS")
            self._fields[name] = _view(self._batch.expand(name), self.device)
        return self._fields[name]

    def set_const(self, env_ids: EnvIds = None) -> None:
        self._batch.set_const(self._ids(env_ids))

    def state_dict(self) -> dict[str, dict[str, torch.Tensor]]:
        b = self._batch
        return {
            "state": {name: torch.from_numpy(np.array(b.bind(name))) for name in STATE_FIELDS},
            "model": {name: field.clone() for name, field in self._fields.items()},
            "outputs": {name: out.clone() for name, out in self._outputs.items()},
        }

    def load_state_dict(self, state: dict[str, dict[str, torch.Tensor]]) -> None:
        missing = {"state", "model", "outputs"} - set(state)
        if missing:
            raise KeyError(f"backend state is missing {sorted(missing)}: "
                           "was it saved by CpuBackend.state_dict()?")
        # Bind first: binding a new output runs a forward pass, which must not run
        # after the saved outputs are written back.
        for name in state["outputs"]:
            self._output(name)
        for name, value in state["model"].items():
            self._check_shape(f"model field {name}", self.model_field(name), value)
            self.model_field(name).copy_(value)
        if state["model"]:
            self.set_const()  # derived constants follow the restored fields
        for name, value in state["state"].items():
            row = self._batch.bind(name)
            self._check_shape(f"state field {name}", row, value)
            row[...] = value.numpy()
        for name, value in state["outputs"].items():
            # Output views are read-only for numpy; their memory is simply where the
            # next call copies its results, so writing the saved ones back is safe.
            self._outputs[name].copy_(value)

    def _check_shape(self, what: str, have, value: torch.Tensor) -> None:
        if tuple(have.shape) != tuple(value.shape):
            raise ValueError(f"{what}: saved shape {tuple(value.shape)} != this backend's "
                             f"{tuple(have.shape)}; resume with the run's own config "
                             "(num_envs, task, scene)")

    def model_of_env(self, env: int) -> mujoco.MjModel:
        """A copy of env ``env``'s model with its per-env fields (rendering, debugging)."""
        return self._batch.get_model(int(env))

    def ray(self, origins: torch.Tensor, directions: torch.Tensor,
            geomgroup: Sequence[int] | None = None, include_static: bool = True,
            exclude_body: int = -1, env_ids: EnvIds = None) -> tuple[torch.Tensor, torch.Tensor]:
        ids = self._ids(env_ids)
        pnt = np.ascontiguousarray(origins.detach().cpu().numpy(), dtype=np.float64)
        vec = np.ascontiguousarray(directions.detach().cpu().numpy(), dtype=np.float64)
        group = None if geomgroup is None else np.asarray(geomgroup, dtype=np.uint8)
        dist, geomid = self._batch.ray(pnt, vec, geomgroup=group, flg_static=include_static,
                                       bodyexclude=exclude_body, ids=ids)
        return torch.from_numpy(dist), torch.from_numpy(geomid)
