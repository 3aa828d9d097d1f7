"""The MuJoCo Warp backend: ``num_envs`` worlds of one model in ``mujoco_warp``.

mujoco_warp's arrays are held as zero-copy torch views (``wp.to_torch``,
:meth:`WarpBackend.raw`) on the warp device named by ``sim.device`` (``cpu`` or
``cuda:N``). mujoco_warp computes in float32 while tasks, sensors and actuation
are float64 code (matmuls and index writes do not mix dtypes), so the interface
tensors (``qpos``, outputs, float model fields) are float64 mirrors on the same
device: inputs are pushed into warp at the start of every call and state and
outputs pulled back at its end. Integer and bool fields are the raw views.
Parity with the CPU backend is within a tolerance, not bit for bit (see
``docs/warp_backend.md``).

Per-env model fields are mujoco_warp's batched model arrays (see
:mod:`.warp_fields`); ``geom_group``, which mujoco_warp shares across worlds, is
kept per env by this backend and applied to rays through per-world geom
visibility. On a CUDA device, each distinct ``step(nstep, refresh)`` is
captured once as a CUDA graph and replayed.
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch

from sparsetrav.core.sim.backend import EnvIds, SimBackend, SimConfig
from sparsetrav.core.sim.cpu import apply_sim_config
from sparsetrav.core.sim.layout import ModelLayout
from sparsetrav.core.sim.warp_capacity import (
    CAPACITY_BITS,
    CHECK_EVERY,
    DEFAULT_NCONMAX,
    default_njmax,
    overflow_message,
)
from sparsetrav.core.sim.warp_fields import (
    EMULATED_FIELDS,
    MAT33_OUTPUTS,
    SET_CONST_OUTPUTS,
    STATE_FIELDS,
    batchable_model_fields,
    copy_model,
    quat_to_mat,
    static_geom_frames,
    tile_per_world,
)
from sparsetrav.core.sim.warp_rays import WarpRays


def import_warp():
    """``(warp, mujoco_warp)``, or an ImportError that says how to install them."""
    try:
        import mujoco_warp
        import warp
    except ImportError as err:
        raise ImportError("sim.backend=warp needs the mujoco-warp package "
                          "(pip install 'sparsetrav-core[warp]', or "
                          "pip install mujoco-warp==4.0.0)") from err
    return warp, mujoco_warp


class WarpBackend(WarpRays, SimBackend):
    """``num_envs`` copies of ``model`` as the worlds of one mujoco_warp Data."""

    def __init__(self, model: mujoco.MjModel, num_envs: int, cfg: SimConfig | None = None) -> None:
        if num_envs < 1:
            raise ValueError(f"num_envs={num_envs}: need at least one environment")
        wp, mjw = import_warp()
        self._wp, self._mjw = wp, mjw
        self.cfg = cfg or SimConfig(backend="warp")
        self.model = apply_sim_config(model, self.cfg)
        self.layout = ModelLayout.from_model(self.model)
        self.num_envs = num_envs
        wp.init()
        try:
            self._dev = wp.get_device(self.cfg.device)
        except (RuntimeError, ValueError) as err:
            raise ValueError(f"sim.device={self.cfg.device!r}: not a warp device here "
                             f"(have {[str(d) for d in wp.get_devices()]})") from err
        self.device = torch.device(str(self._dev))
        self._graphs: dict[tuple[int, bool], object] = {}
        self._use_graphs = self._dev.is_cuda and self.cfg.cuda_graph
        with wp.ScopedDevice(self._dev):
            self._m = mjw.put_model(self.model)
            # cfrc_ext (external contact forces per body) is an output the base reward
            # block reads; mujoco_warp fills it only when asked to.
            self._m.opt.run_rne_postconstraint = True
            # Sized from the model, not mujoco_warp's defaults (see warp_capacity).
            self.nconmax = self.cfg.nconmax or DEFAULT_NCONMAX
            self.njmax = self.cfg.njmax or default_njmax(self.model, self.nconmax)
            self._d = mjw.make_data(self.model, nworld=num_envs, nconmax=self.nconmax,
                                    njmax=self.njmax)
        self._batchable = batchable_model_fields(type(self._m))
        d = self._d
        # name -> (raw float32 view, float64 mirror); the mirror is what callers see.
        self._inputs = {name: self._mirror(self._view(getattr(d, name)))
                        for name in ("qpos", "qvel", "ctrl", "qfrc_applied", "xfrc_applied")}
        self.qpos, self.qvel, self.ctrl, self.qfrc_applied, self.xfrc_applied = (
            self._inputs[n][1] for n in ("qpos", "qvel", "ctrl", "qfrc_applied", "xfrc_applied"))
        self._outputs: dict[str, tuple[torch.Tensor, torch.Tensor]] = {}
        self._fields: dict[str, tuple[torch.Tensor, torch.Tensor]] = {}
        self._derived_batched = False
        self._kinematics_stale = False
        self._ray_buffers: dict[int, tuple] = {}
        self._static_geoms = static_geom_frames(self.model, self.device)
        # Overflow flags collected on the device (a reset clears a world's own).
        self._overflow = torch.zeros(num_envs, dtype=torch.int32, device=self.device)
        self._unchecked_steps = 0
        self.reset()
        self.forward()

    # -- views -----------------------------------------------------------------
    def _view(self, array) -> torch.Tensor:
        return self._wp.to_torch(array, requires_grad=False)

    @staticmethod
    def _mirror(raw: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if raw.is_floating_point():
            return raw, raw.double()
        return raw, raw  # ints and bools: no conversion needed, share the array

    def _push(self) -> None:
        """Write callers' float64 inputs and model fields into warp's arrays."""
        for group in (self._inputs, self._fields):
            for raw, mirror in group.values():
                if mirror is not raw:
                    raw.copy_(mirror)

    def _pull(self, rows: torch.Tensor | None = None) -> None:
        """Read state and bound outputs back into the float64 mirrors (``rows``: envs)."""
        for group in (self._inputs, self._outputs):
            for raw, mirror in group.values():
                if mirror is raw:
                    continue
                if rows is None:
                    mirror.copy_(raw)
                else:
                    mirror[rows] = raw[rows].to(mirror.dtype)

    def raw(self, name: str) -> torch.Tensor:
        """Zero-copy float32 view of a mujoco_warp Data array (N, ...), e.g. for a GPU
        consumer that wants no copies; read it after a call, do not keep it across
        ``model_field`` calls (batching a model field reallocates that field only)."""
        return self._view(getattr(self._d, name))

    def _output(self, name: str) -> torch.Tensor:
        if name not in self._outputs:
            array = getattr(self._d, name, None)
            if array is None or not hasattr(array, "shape"):
                raise KeyError(f"{name!r} is not a mujoco_warp Data array; see "
                               "mujoco_warp.Data for the outputs it has")
            view = self._view(array)
            if name in MAT33_OUTPUTS:
                view = view.view(*view.shape[:-2], 9)
            self._outputs[name] = self._mirror(view)
        return self._outputs[name][1]

    def output(self, name: str) -> torch.Tensor:
        """Any other Data output, (N, ...), e.g. ``cfrc_ext`` (N, nbody, 6) (torque, force)."""
        return self._output(name)

    # -- stepping ----------------------------------------------------------------
    def _scope(self):
        return self._wp.ScopedDevice(self._dev)

    def _refresh(self) -> None:
        # Position and velocity stages (and their sensors) at the new state, as the
        # CPU backend's mjSTAGE_VEL; contact forces stay those of the last solve.
        mjw, m, d = self._mjw, self._m, self._d
        mjw.fwd_position(m, d)
        mjw.sensor_pos(m, d)
        mjw.fwd_velocity(m, d)
        mjw.sensor_vel(m, d)

    def _advance(self, nstep: int, refresh: bool) -> None:
        for _ in range(nstep):
            self._mjw.step(self._m, self._d)
        if refresh:
            self._refresh()

    def step(self, nstep: int = 1, refresh: bool = True) -> None:
        self._push()
        with self._scope():
            if not self._use_graphs:
                self._advance(nstep, refresh)
            else:
                graph = self._graphs.get((nstep, refresh))
                if graph is None:
                    with self._wp.ScopedCapture(device=self._dev) as capture:
                        self._advance(nstep, refresh)
                    graph = self._graphs[(nstep, refresh)] = capture.graph
                self._wp.capture_launch(graph)
        self._pull()
        self._kinematics_stale = not refresh
        self._collect_overflow()
        self._unchecked_steps += nstep
        if self._unchecked_steps >= CHECK_EVERY:
            self.check_capacity()

    def _collect_overflow(self) -> None:
        self._overflow |= self._view(self._d.overflow) & CAPACITY_BITS

    def check_capacity(self) -> None:
        """Raise if a world ran out of contacts or constraint rows since the last check."""
        self._unchecked_steps = 0
        flags = self._overflow.tolist()  # the one host sync
        bad = [w for w, f in enumerate(flags) if f]
        if bad:
            bits = 0
            for w in bad:
                bits |= flags[w]
            self._overflow.zero_()
            raise RuntimeError(overflow_message(bits, bad, self.nconmax, self.njmax))

    def _mask(self, env_ids: EnvIds) -> np.ndarray | None:
        ids = self._ids(env_ids)
        if ids is None:
            return None
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[ids] = True
        return mask

    def forward(self, env_ids: EnvIds = None) -> None:
        # mujoco_warp runs every world; only the envs asked for get their outputs
        # pulled, so the others keep what their last step left (as on the CPU backend).
        mask = self._mask(env_ids)
        self._push()
        with self._scope():
            self._mjw.forward(self._m, self._d)
        self._pull(None if mask is None else torch.from_numpy(mask).to(self.device))
        self._kinematics_stale = False

    def reset(self, env_ids: EnvIds = None, keyframe: int | str | None = None) -> None:
        wp = self._wp
        mask = self._mask(env_ids)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        self._push()  # envs not reset keep the inputs callers wrote
        self._collect_overflow()  # reset_data clears the reset worlds' flags
        with self._scope():
            if keyframe is None:
                self._mjw.reset_data(self._m, self._d, wp.array(mask, dtype=bool))
            else:
                key = self.layout.keyframe(keyframe) if isinstance(keyframe, str) else int(keyframe)
                if not 0 <= key < self.model.nkey:
                    raise IndexError(f"keyframe {key} out of range [0, {self.model.nkey})")
                # Worlds given key -1 are left untouched by reset_data_keyframe.
                keys = np.where(mask, key, -1).astype(np.int32)
                self._mjw.reset_data_keyframe(self._m, self._d, wp.array(keys, dtype=int))
            # The CPU backend's reset runs mj_forward; so do we, so a caller that reads
            # xpos or sensors right after a reset sees the reset state, not the last step's.
            self._mjw.forward(self._m, self._d)
        self._pull(torch.from_numpy(mask).to(self.device))  # cleared inputs, fresh outputs
        self._kinematics_stale = False

    def failed_envs(self) -> torch.Tensor:
        """Envs whose state is no longer finite (mujoco_warp has no per-world status)."""
        bad = ~(torch.isfinite(self.qpos).all(dim=1) & torch.isfinite(self.qvel).all(dim=1))
        return torch.nonzero(bad.cpu()).reshape(-1)

    def failure_message(self, env: int) -> str:
        return f"env {int(env)}: non-finite qpos/qvel (diverged physics)"

    # -- per-env model fields ----------------------------------------------------
    def _batch(self, name: str) -> None:
        array = getattr(self._m, name)
        if array is None or array.size == 0:
            return
        setattr(self._m, name, tile_per_world(self._wp, array, self.num_envs))
        self._graphs.clear()  # graphs hold the old arrays' addresses

    def model_field(self, name: str) -> torch.Tensor:
        if name in self._fields:
            return self._fields[name][1]
        if name in EMULATED_FIELDS:
            shared = torch.from_numpy(np.array(getattr(self.model, name))).to(self.device)
            field = shared.expand(self.num_envs, *shared.shape).clone()
            self._fields[name] = (field, field)
            return field
        if name not in self._batchable:
            raise KeyError(f"{name!r} is not a per-world model field in mujoco_warp; "
                           f"batchable: see leading '*' fields of mujoco_warp.Model")
        if not self._derived_batched:
            for derived in SET_CONST_OUTPUTS:
                self._batch(derived)
            self._derived_batched = True
        self._batch(name)
        self._fields[name] = self._mirror(self._view(getattr(self._m, name)))
        return self._fields[name][1]

    def set_const(self, env_ids: EnvIds = None) -> None:
        # Every world is recomputed: those not edited get the same constants back.
        self._push()
        with self._scope():
            self._mjw.set_const(self._m, self._d)
        for raw, mirror in self._fields.values():
            if mirror is not raw:
                mirror.copy_(raw)  # set_const may rewrite edited fields (e.g. geom_size)
        self._place_static_geoms()

    def _place_static_geoms(self) -> None:
        """World-welded geoms' poses from the per-world ``geom_pos``/``geom_quat``.

        mujoco_warp's kinematics computes the pose of a geom welded to the world only
        once, in ``make_data``, from the shared model; terrain variants move exactly
        such geoms per world, so their ``geom_xpos``/``geom_xmat`` are written here.
        """
        if not ({"geom_pos", "geom_quat"} & set(self._fields)):
            return
        ids, body_pos, body_mat = self._static_geoms
        if ids.numel() == 0:
            return
        pos = self._view(self._m.geom_pos)[:, ids]  # (N|1, G, 3)
        rot = quat_to_mat(self._view(self._m.geom_quat)[:, ids])  # (N|1, G, 3, 3)
        xpos = body_pos + (body_mat @ pos[..., None])[..., 0]
        xmat = body_mat @ rot
        geom_xpos, geom_xmat = self.raw("geom_xpos"), self.raw("geom_xmat")
        geom_xpos[:, ids] = xpos.expand(self.num_envs, -1, -1)
        geom_xmat[:, ids] = xmat.expand(self.num_envs, -1, -1, -1)

    # -- snapshots -----------------------------------------------------------------
    def _state_arrays(self) -> dict[str, torch.Tensor]:
        out = {}
        for name in STATE_FIELDS:
            array = getattr(self._d, name, None)
            if array is not None and array.size:
                out[name] = self._view(array)
        return out

    def state_dict(self) -> dict[str, dict[str, torch.Tensor]]:
        self._push()  # inputs written since the last call are part of the state
        return {
            "state": {name: v.clone() for name, v in self._state_arrays().items()},
            "model": {name: mirror.clone() for name, (_, mirror) in self._fields.items()},
            "outputs": {name: raw.clone() for name, (raw, _) in self._outputs.items()},
        }

    def load_state_dict(self, state: dict[str, dict[str, torch.Tensor]]) -> None:
        missing = {"state", "model", "outputs"} - set(state)
        if missing:
            raise KeyError(f"backend state is missing {sorted(missing)}: "
                           "was it saved by WarpBackend.state_dict()?")
        for name, value in state["model"].items():
            self._copy(f"model field {name}", self.model_field(name), value)
        if state["model"]:
            self.set_const()
        arrays = self._state_arrays()
        for name, value in state["state"].items():
            if name not in arrays:
                raise KeyError(f"state field {name!r} is not in this backend's state")
            self._copy(f"state field {name}", arrays[name], value)
        for name, value in state["outputs"].items():
            self._output(name)
            self._copy(f"output {name}", self._outputs[name][0], value)
        self._pull()
        self._kinematics_stale = False

    @staticmethod
    def _copy(what: str, have: torch.Tensor, value: torch.Tensor) -> None:
        if tuple(have.shape) != tuple(value.shape):
            raise ValueError(f"{what}: saved shape {tuple(value.shape)} != this backend's "
                             f"{tuple(have.shape)}; resume with the run's own config "
                             "(num_envs, task, scene, sim.backend)")
        have.copy_(value)

    def model_of_env(self, env: int) -> mujoco.MjModel:
        """A copy of the host model with env ``env``'s per-env fields written in."""
        m = copy_model(self.model)
        for name, (_, field) in self._fields.items():
            target = getattr(m, name)
            target[...] = field[int(env)].detach().cpu().numpy().reshape(target.shape)
        mujoco.mj_setConst(m, mujoco.MjData(m))
        return m
