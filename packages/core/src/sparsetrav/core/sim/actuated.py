"""A robot in a backend driven through the actuation pipeline: one call = one control step.

This is the path every control step takes (DESIGN, "Data flow of one control
step"): joint targets → soft-band filter → for each physics substep: PD →
DC-motor envelope scaled by the battery factor ν_{t-1} → effort clip → physics
step, with battery and thermal states stepped from the applied torques.
"""

from __future__ import annotations

import numpy as np
import torch

from sparsetrav.core.actuation import ActuationPipeline
from sparsetrav.core.actuation.target_filter import FilterResult
from sparsetrav.core.sim.backend import SimBackend


def _as_index(idx: np.ndarray, device: torch.device) -> slice | torch.Tensor:
    """A slice when the addresses are contiguous (a view, no gather), else an index tensor
    on the backend's device (a CPU index into CUDA rows would cost a copy per use)."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return torch.as_tensor(idx, device=device)


class ActuatedRobot:
    """Joint-space view of a robot in ``backend``, actuated by ``pipeline``.

    Attributes:
        q: ``(N, J)`` joint positions [rad] (a view when the joints are contiguous).
        qd: ``(N, J)`` joint velocities [rad/s].
    """

    def __init__(self, backend: SimBackend, pipeline: ActuationPipeline) -> None:
        names = pipeline.joints.names
        layout = backend.layout
        if pipeline.config.dt != layout.timestep:
            raise ValueError(
                f"actuation.dt={pipeline.config.dt} s but the model steps at "
                f"{layout.timestep} s; set both to the same physics timestep")
        self.backend = backend
        self.pipeline = pipeline
        self.substeps = pipeline.config.substeps
        self._qpos = _as_index(layout.qpos_index(names), backend.device)
        self._dof = _as_index(layout.dof_index(names), backend.device)
        joint_ids = [layout.joint(n) for n in names]
        act_of_joint = {int(j): a for a, j in enumerate(layout.actuator_trnid)}
        missing = [n for n, j in zip(names, joint_ids, strict=True) if j not in act_of_joint]
        if missing:
            raise ValueError(f"joints without a motor actuator in the model: {missing}")
        self._ctrl = _as_index(np.array([act_of_joint[j] for j in joint_ids], dtype=np.int64),
                               backend.device)

    @property
    def q(self) -> torch.Tensor:
        return self.backend.qpos[:, self._qpos]

    @property
    def qd(self) -> torch.Tensor:
        return self.backend.qvel[:, self._dof]

    def control_step(self, targets: torch.Tensor, refresh_outputs: bool = True) -> FilterResult:
        """Apply ``targets`` (N, J) [rad] for one control step (``substeps`` physics steps).

        ``refresh_outputs`` recomputes position/velocity outputs (xpos, site poses,
        sensors) at the final state, which costs about 15% of a control step on the
        PM-01 (measured, ``make bench``). Without it they describe the state one
        substep earlier, as after ``mj_step``; qpos and qvel are always current, and
        ray casts compute their own kinematics.
        """
        result = self.pipeline.set_targets(targets)
        qpos, qvel, ctrl = self.backend.qpos, self.backend.qvel, self.backend.ctrl
        last = self.substeps - 1
        for i in range(self.substeps):
            tau = self.pipeline.torque(qpos[:, self._qpos], qvel[:, self._dof])
            ctrl[:, self._ctrl] = tau
            # Only the control step's final state needs current outputs (rewards, sensors).
            self.backend.step(1, refresh=refresh_outputs and i == last)
        return result

    def reset(self, env_ids=None, keyframe: int | str | None = None) -> None:
        """Reset the physics and the actuation state (battery full, thermal cold)."""
        self.backend.reset(env_ids, keyframe=keyframe)
        self.pipeline.reset(env_ids)
