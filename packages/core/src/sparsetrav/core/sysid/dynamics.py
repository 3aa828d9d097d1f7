"""The ``dynamics`` replay channel: short windows rolled out from measured states.

Each window starts from the measured q, q̇ of one joint-state sample and runs
``WINDOW_S`` of simulation under the logged commanded targets through the
simulator's own path (:class:`ActuatedRobot`: ``ActuationPipeline`` ->
``CpuBackend`` physics, 4 substeps per control step); predicted q, q̇ at the
window's samples are compared with the measured ones. This is where effects
that do not change the torque computed from the measured state show: joint
friction (MuJoCo's dof fields) and a motor zero offset (the drive sees the
encoder's ``q + δ`` in both sim and log, but gravity acts on the true ``q``).

Choices (docs/sysid.md, "Dynamics channel"):

* Windows of 0.2 s (10 control steps): long enough for a friction or
  gravity-gradient error to build up against the stand PD (natural periods
  20-130 ms), short enough that the measured start state's noise and the
  model's own mass / armature errors stay below the effects worth naming.
  At most ``MAX_WINDOWS`` windows, evenly spread, bound the cost on long logs.
* Fixed base only. The log holds joint states, not the base's pose and twist
  (``/imu`` gives orientation, no position or linear velocity), so a floating
  base cannot be started from measured states. A scene without a free joint is
  used as is; a floating scene is welded only when the log says the robot was
  on a stand (``stand: true`` in ``/sparsetrav/config``); else the channel is
  skipped with a note.
* Battery factor and thermal state are the measured / replayed ones at every
  control step (as in the actuator channel), so the battery and thermal models'
  errors stay in their own channels; effects accepted on the actuator channel
  are applied as fixed values (``depends_on``), so their trajectory change is
  not mistaken for friction.
* Rows are q residuals (rad) and q̇ residuals times the control period (rad:
  the position change a velocity error makes over one control step), over
  every joint. Fixed weights, not noise floors estimated from the residual: at
  50 Hz the PD's own 8-20 Hz ringing is not smooth between samples, so a
  difference-based floor of the rollout error measures the model error, not
  the sensor (it grew 3-5x with a hidden effect). For the synthetic sensors the
  two rows have about the same noise (2e-4 rad; 0.01 rad/s x 0.02 s).
* Windows start at sample ``MAX_DELAY_STEPS`` or later: a delayed drive acts on
  targets from before the window, which the log holds from there on.
* Windows in which the state comes within ``CONTACT_MARGIN`` of a contact or
  a joint limit are dropped: a contact switches on or off with millimetres of
  state, so such a window's residual jumps with the parameters and with the
  start state's noise (on the synthetic stand the feet touch in a fifth of the
  samples; with them in, successive finite-difference slopes of the zero
  offset were nearly orthogonal and Gauss-Newton stalled). "The state" is the
  measured one and, for effects that move the true state off it (a zero
  offset: true q = measured - δ, ``extra["state_offset"]``), the measured one
  shifted across that parameter's bounds: a -0.035 rad offset hid foot
  contacts the measured states did not show, and its fit stopped at -0.006.

``mujoco.rollout`` is not used: it rolls out open-loop control sequences, and
the PD + envelope + battery loop closes every substep in the torch pipeline.
The batch underneath (``mujoco.batch``, via ``CpuBackend``) runs the windows
of all candidates as parallel simulations instead.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping, Sequence

import mujoco
import mujoco.batch
import numpy as np
import torch

from sparsetrav.core.actuation import ActuationConfig, ActuationPipeline
from sparsetrav.core.actuation.delay import MAX_DELAY_STEPS
from sparsetrav.core.logs import LogFormatError, RobotLog
from sparsetrav.core.sim.actuated import ActuatedRobot
from sparsetrav.core.sim.backend import SimConfig
from sparsetrav.core.sim.cpu import CpuBackend
from sparsetrav.core.sysid.channels import (
    ActuatorChannel,
    Values,
    _ActuationChannel,
    command_index,
    delayed_index,
    latency_substeps,
    substep_torques,
)
from sparsetrav.core.sysid.effect import Effect

WINDOW_S = 0.2
MAX_WINDOWS = 24
CONTACT_MARGIN = 0.01  # m (between two geoms) and rad (to a joint limit)

# MjModel fields a model-side effect may write, carried per simulation (numeric arrays).
_MODEL_FIELDS = None


def _model_fields(model: mujoco.MjModel) -> list[str]:
    global _MODEL_FIELDS
    if _MODEL_FIELDS is None:
        _MODEL_FIELDS = sorted(f for f in mujoco.batch.MODEL_FIELDS if not f.startswith("opt.")
                               and isinstance(getattr(model, f, None), np.ndarray))
    return _MODEL_FIELDS


class DynamicsChannel(_ActuationChannel):
    """Windows rolled out from measured states; residual predicted - measured (q; q̇ x dt).

    Attributes (besides Channel's): starts (W,) sample index of each window start;
    steps: samples per window; row_names: ``<joint>`` (q rows) and ``<joint>.qd``.
    """

    name, unit = "dynamics", "rad"
    depends_on = ("actuator", "battery")
    # Two Gauss-Newton iterations (secant steps of a resolution: see the effects'
    # fd_step), the folds sharing the full-data path until the last (fit.fit_many):
    # a replay pass costs ~40 µs per simulation substep, the bulk of an analysis.
    gn_iterations = 2
    shared_jacobian = True

    def __init__(self, log: RobotLog, base: ActuationConfig, joints, effects: Mapping[str, Effect],
                 model: mujoco.MjModel):
        super().__init__(log, base, joints, effects)
        self.model = model
        self.sim = SimConfig(dt=base.dt)
        names = list(joints.names)
        self._dof_ids = [int(model.jnt_dofadr[model.joint(n).id]) for n in names]
        j = log.q.shape[1]
        self.steps = max(1, round(WINDOW_S / base.control_dt))
        shifts = {0.0}
        for effect in effects.values():  # effects that move the true state off the measured
            for p in effect.params:
                if p.name == effect.extra.get("state_offset"):
                    shifts |= set(np.linspace(p.low, p.high, 5).tolist())
        self.starts = self._window_starts(log, self.steps,
                                          self._clear(log, model, names, sorted(shifts)))
        if self.starts.size < 4:
            raise LogFormatError(
                f"log {log.path}: only {self.starts.size} dynamics windows of {WINDOW_S} s free "
                "of NaN joint states, contacts and joint limits; at least 4 are needed (a "
                "longer log, or one in free motion)")
        self._cmd = torch.from_numpy(log.cmd_q[command_index(log)])
        q, qd = log.q, np.nan_to_num(log.qd)
        take = self.starts[:, None] + np.arange(1, self.steps + 1)[None]  # (W, L) samples
        self._q0 = torch.from_numpy(q[self.starts])
        self._qd0 = torch.from_numpy(qd[self.starts])
        self._meas = np.stack([q[take], qd[take]], axis=2)  # (W, L, 2, J)
        self._v = None
        if log.voltage.size:
            self._v = torch.from_numpy(np.interp(log.t, log.battery_t, log.voltage))
        self._thermal = None
        if log.has_effort:
            self._thermal = ActuatorChannel._replay_thermal(
                base, joints, substep_torques(log, base, joints))
        self.times = np.broadcast_to(log.t[take][:, :, None, None], self._meas.shape).ravel()
        self.joint = np.broadcast_to((np.arange(2)[:, None] * j + np.arange(j)[None]),
                                     self._meas.shape).ravel()
        self.row_names = (*names, *(f"{n}.qd" for n in names))
        self._weight = np.array([1.0, base.control_dt])[:, None]  # (2, 1): rad, rad/s x s
        self._free = None  # free-response basis of structure_residual, on first use

    @staticmethod
    def _clear(log: RobotLog, model: mujoco.MjModel, names: list[str],
               shifts: Sequence[float] = (0.0,)) -> np.ndarray:
        """(T,) samples whose measured state is finite and, less each of ``shifts`` (rad,
        all joints), clear of contacts and joint limits."""
        check = copy.copy(model)
        check.geom_margin[:] = 0.5 * CONTACT_MARGIN  # a pair's margin is the sum of its geoms'
        check.jnt_margin[:] = CONTACT_MARGIN
        data = mujoco.MjData(check)
        qadr = [check.jnt_qposadr[check.joint(n).id] for n in names]
        ok = np.isfinite(log.q).all(1) & np.isfinite(log.qd).all(1)
        limit = mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT
        for k in np.flatnonzero(ok):
            for shift in shifts:
                data.qpos[qadr] = log.q[k] - shift
                mujoco.mj_fwdPosition(check, data)
                if data.ncon or np.any(data.efc_type[:data.nefc] == limit):
                    ok[k] = False
                    break
        return ok

    @staticmethod
    def _window_starts(log: RobotLog, steps: int, ok: np.ndarray) -> np.ndarray:
        """Non-overlapping window starts whose samples are all ``ok``, at most MAX_WINDOWS."""
        t = log.q.shape[0]
        starts = np.array([k for k in range(MAX_DELAY_STEPS, t - steps, steps)
                           if ok[k:k + steps + 1].all()], dtype=np.int64)
        if starts.size > MAX_WINDOWS:  # evenly spread: folds keep windows from all of the log
            starts = starts[np.round(np.linspace(0, starts.size - 1, MAX_WINDOWS)).astype(int)]
        return starts

    def measured_of(self, joint: int) -> np.ndarray:
        """Measured series of row kind ``joint`` (q of joint j, or q̇ x dt for j >= J)."""
        j = self.log.q.shape[1]
        kind, jj = divmod(int(joint), j)
        return (self._meas[:, :, kind, jj] * self._weight[kind, 0]).ravel()

    def residuals(self, candidates: Sequence[Values]) -> np.ndarray:
        return (self._raw(candidates) * self._weight).reshape(len(candidates), -1)

    def _raw(self, candidates: Sequence[Values], start: tuple[float, float] = (0.0, 0.0)
             ) -> np.ndarray:
        """(B, W, L, 2, J) predicted minus measured, rad and rad/s; ``start`` offsets q0, q̇0."""
        w, steps = self.starts.size, self.steps
        out = np.zeros((len(candidates), w, steps, 2, self.log.q.shape[1]))
        for key, idx, configs in self._grouped(candidates):
            fields = [self._model_values(candidates[i]) for i in idx]
            out[idx] = self._rollout(key, configs, fields, start,
                                     [candidates[i] for i in idx])
        return out - self._meas[None]

    def structure_residual(self, residual: np.ndarray) -> np.ndarray:
        """``residual`` (R,) less, per window and joint, its best fit by free responses.

        The measured start state is noisy (on the synthetic stand 0.01 rad/s of
        velocity noise rings the 2 Hz legs by ~6e-4 rad over a window): a smooth,
        zero-mean error that is replay noise, not model error. What the unexplained
        report and the finder's withdrawal rule test is the rest, after removing the
        window's response to a start-state error of each joint (its own q0 and q̇0;
        cross-coupling through the mass matrix is small). Null logs: largest
        structure ratio 2.6 before, 1.4 after; a 2% mass error stays flagged (3.7).
        """
        if self._free is None:
            eps = 1e-3  # rad, and 1e-2 rad/s: linear, far above round-off
            base = self._raw([{}])[0]
            self._free = np.stack([(self._raw([{}], (eps, 0.0))[0] - base) / eps,
                                   (self._raw([{}], (0.0, 10 * eps))[0] - base) / (10 * eps)],
                                  axis=-1) * self._weight[..., None]  # (W, L, 2, J, 2)
        w, steps, _, j = self._meas.shape
        r = residual.reshape(w, steps, 2, j)
        a = self._free.transpose(0, 3, 1, 2, 4).reshape(w, j, 2 * steps, 2)
        y = r.transpose(0, 3, 1, 2).reshape(w, j, 2 * steps)
        ata = np.einsum("wjri,wjrk->wjik", a, a) + 1e-18 * np.eye(2)
        coef = np.linalg.solve(ata, np.einsum("wjri,wjr->wji", a, y)[..., None])[..., 0]
        rest = y - np.einsum("wjri,wji->wjr", a, coef)
        return rest.reshape(w, j, steps, 2).transpose(0, 2, 3, 1).reshape(-1)

    def _model_values(self, values: Values) -> dict[str, np.ndarray]:
        """MjModel fields the candidate's model-side effects change (name -> new array)."""
        mine = {n: v for n, v in values.items() if self.effects[n].apply_model is not None}
        if not mine:
            return {}
        model = copy.copy(self.model)
        names: set[str] = set()
        for name, params in mine.items():
            effect = self.effects[name]
            effect.apply_model(model, effect.check(params), self._dof_ids)
            # An effect may declare the fields it writes; else every field is compared.
            names |= set(effect.extra.get("model_fields", _model_fields(model)))
        return {f: getattr(model, f).copy() for f in sorted(names)
                if not np.array_equal(getattr(model, f), getattr(self.model, f))}

    def _rollout(self, key: ActuationConfig, configs: list[ActuationConfig],
                 fields: list[dict[str, np.ndarray]], start: tuple[float, float],
                 values: Sequence[Values]) -> np.ndarray:
        """(C, W, L, 2, J) predicted q (as the encoder reads it, q + δ) and q̇."""
        c, w, steps = len(configs), self.starts.size, self.steps
        n, j = c * w, self.log.q.shape[1]
        backend = CpuBackend(self.model, n, self.sim)  # env = candidate * W + window
        lags = [latency_substeps(cfg, self.effects, v) for cfg, v in zip(configs, values,
                                                                         strict=True)]
        substep_lag = any(lag is not None for lag in lags)
        if substep_lag:  # per-substep targets below (the delay model counts whole steps)
            whole = key.substeps * key.delay.steps
            lag = torch.tensor([whole if x is None else x for x in lags for _ in range(w)])
            key = dataclasses.replace(key, delay=dataclasses.replace(key.delay, steps=0))
        pipe = ActuationPipeline(key, num_envs=n, joints=self.joints)
        self._set_per_env(pipe, [cfg for cfg in configs for _ in range(w)],
                          [v for v in values for _ in range(w)])
        changed = sorted({f for fv in fields for f in fv})
        for f in changed:
            per_env = backend.model_field(f)
            for ci, fv in enumerate(fields):
                if f in fv:
                    per_env[ci * w:(ci + 1) * w] = torch.from_numpy(np.asarray(fv[f]))
        if set(changed) & set(mujoco.MjModel._setconst_inputs):
            backend.set_const()
        robot = ActuatedRobot(backend, pipe)
        # The true state is the measured one less the encoder's zero offset.
        delta = (pipe.offsets.zero_offset if pipe.offsets.enabled
                 else torch.zeros(n, j, dtype=torch.float64))
        layout = backend.layout
        backend.qpos[:, torch.from_numpy(layout.qpos_index(self.joints.names))] = (
            self._q0.repeat(c, 1) + start[0] - delta)
        backend.qvel[:, torch.from_numpy(layout.dof_index(self.joints.names))] = (
            self._qd0.repeat(c, 1) + start[1])
        starts = torch.from_numpy(self.starts).repeat(c)
        if pipe.delay.active:  # the drives still act on the targets of the steps before
            for lag in range(pipe.delay.params.steps, 0, -1):
                pipe.set_targets(self._cmd[(starts - lag).clamp(min=0)])
        pred = np.zeros((c * w, steps, 2, j))
        for s in range(steps):
            k = starts + s
            if self._v is not None and pipe.battery.enabled:
                pipe.battery.voltage.copy_(self._v[k])
                pipe.battery.nu_prev.copy_(self._v[k] / key.battery.v_nom)
            if self._thermal is not None:
                pipe.thermal_model.state.copy_(self._thermal[k])
            if substep_lag:
                for i in range(key.substeps):
                    pipe.set_targets(self._cmd[delayed_index(k, i, lag, key.substeps)])
                    tau = pipe.torque(robot.q, robot.qd)
                    backend.ctrl[:, robot._ctrl] = tau
                    backend.step(1, refresh=False)
            else:
                robot.control_step(self._cmd[k], refresh_outputs=False)
            pred[:, s, 0] = (robot.q + delta).numpy()
            pred[:, s, 1] = robot.qd.numpy()
        return pred.reshape(c, w, steps, 2, j)


def dynamics_model(log: RobotLog, robot, scene_xml: str | None = None
                   ) -> tuple[mujoco.MjModel | None, str]:
    """The fixed-base model the windows roll out in, or (None, why not).

    ``scene_xml`` (``--scene``) replaces the log's ``/sparsetrav/scene``. Without a
    scene that holds the robot, a log marked ``stand: true`` uses the project's
    stand (:mod:`.stand`).
    """
    from sparsetrav.core.sysid.stand import build_stand_spec

    stand = bool(log.config.get("stand", False))
    xml = scene_xml or log.scene_xml
    names = list(robot.joint_names)
    spec = None
    if xml:
        try:
            spec = mujoco.MjSpec.from_string(xml)
            have = {j.name for j in spec.joints}
        except ValueError as err:  # MjSpec.from_string raises ValueError on bad XML
            return None, (f"dynamics channel skipped: /sparsetrav/scene (or --scene) does not "
                          f"compile ({str(err).splitlines()[0]}); pass a valid MJCF with --scene")
        missing = [n for n in names if n not in have]
        if missing:
            spec = None
            if not stand:
                return None, (f"dynamics channel skipped: the scene lacks the robot's joints "
                              f"({missing[:3]}...); pass the robot's scene with --scene, or "
                              "mark a stand log with 'stand: true' in /sparsetrav/config")
    if spec is None:
        if not stand:
            return None, ("dynamics channel skipped: no scene in the log "
                          "(/sparsetrav/scene); pass one with --scene")
        spec = build_stand_spec(robot)
    free = [j for j in spec.joints if j.type == mujoco.mjtJoint.mjJNT_FREE]
    if free and not stand:
        return None, ("dynamics channel skipped: the robot's base floats in the scene (free "
                      "joint) and the log holds no base pose or velocity, so windows cannot "
                      "start from measured states; record on a stand (a scene without the "
                      "free joint, or 'stand: true' in /sparsetrav/config)")
    for joint in free:  # on a stand the base is welded where the scene puts it
        spec.delete(joint)
    for key in list(spec.keys):
        spec.delete(key)  # keyframes carry the deleted free joints' qpos
    try:
        model = spec.compile()
    except ValueError as err:
        return None, (f"dynamics channel skipped: the scene does not compile "
                      f"({str(err).splitlines()[0]}); pass a valid MJCF with --scene")
    bad = [n for n in names if model.jnt_type[model.joint(n).id] != mujoco.mjtJoint.mjJNT_HINGE]
    if bad:
        return None, f"dynamics channel skipped: joints {bad} are not hinges in the scene"
    return model, ""
