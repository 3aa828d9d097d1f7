"""Left/right mirrors of an env's states, actions and observation groups (y -> -y).

An observation group is mirrored term by term (the env's layout of each emitted group,
``SparsetravEnv.observation_layout``): a term whose config names a ``mirror`` (the
functions below: the proprio history, contacts, base velocity, thermal, invariant
columns) is mapped by it; the others (``command``, the task's head of ``privileged``,
its tail of ``critic_state``, ``aux``) by the task's
:meth:`~sparsetrav.core.env.task.Task.mirror_observation` with the group's name. A
group neither knows (``lidar``) is refused, naming it. Frame conventions:
:mod:`sparsetrav.core.sim.mirror`.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from sparsetrav.core.sim.mirror import (
    AXIAL,
    POLAR,
    QUAT,
    ColumnMirror,
    joint_mirror,
    mirror_partners,
)

#: [rad] how far from its own mirror the default pose and the action offset may be: actions
#: and q_rel mirror linearly only about a symmetric pose (the ladder tasks' nominal hang,
#: solved on the CAD, is 1.3e-4 rad from symmetric)
POSE_TOL = 1e-2
#: the free base's part of qpos (position polar, quaternion) and of qvel (linear polar,
#: angular axial; also the base velocity in ``privileged``), and the gyro + gravity of a
#: ``proprio`` frame
BASE_QPOS = ColumnMirror.join(ColumnMirror.vectors(POLAR), ColumnMirror.vectors(QUAT))
BASE_QVEL = ColumnMirror.join(ColumnMirror.vectors(POLAR), ColumnMirror.vectors(AXIAL))
GYRO_GRAVITY = ColumnMirror.join(ColumnMirror.vectors(AXIAL), ColumnMirror.vectors(POLAR))


class EnvMirror:
    """Mirrors of one :class:`~sparsetrav.core.env.vec_env.SparsetravEnv`'s tensors.

    Attributes: joints (:class:`JointMirror` of the robot's J joints, pipeline order),
    actions (the same restricted to the A action joints), contacts (C,) long, the
    partner of each contact body (hands then feet).
    """

    def __init__(self, env) -> None:
        self.env = env
        names = env.pipeline.joints.names
        self.joints = joint_mirror(env.model, names)
        self.actions = self.joints.subset(env.ids.action_joints)
        robot = env.robot
        bodies = list(robot.hand_bodies) + list(robot.foot_bodies)
        self.contacts = torch.tensor(mirror_partners(bodies))
        layout = env.backend.layout
        self.qpos_ids = torch.as_tensor(layout.qpos_index(names))
        self.dof_ids = torch.as_tensor(layout.dof_index(names))
        for label, pose in (("default pose", env.pipeline.joints.default_pos),
                            ("action offset", env.action_offset)):
            err = float((self.joints.angles(pose) - pose).abs().max())
            if err > POSE_TOL:
                raise ValueError(f"mirror: the {label} is {err:.3g} rad from its own mirror "
                                 f"(> {POSE_TOL}); actions cannot be mirrored about it")
        if layout.nq != 7 + len(names) or layout.nv != 6 + len(names):
            raise ValueError(f"mirror: the model has nq={layout.nq}, nv={layout.nv}; only a "
                             f"free base and the robot's {len(names)} hinges can be mirrored")

    # -- states and actions -------------------------------------------------------------
    def qpos(self, qpos: torch.Tensor) -> torch.Tensor:
        """(n, nq) mirrored positions: base (x, -y, z), quaternion (w, -x, y, -z), joints."""
        return self._state(qpos, BASE_QPOS, self.qpos_ids)

    def qvel(self, qvel: torch.Tensor) -> torch.Tensor:
        """(n, nv) mirrored velocities: base linear (world, polar), angular (body, axial),
        joints."""
        return self._state(qvel, BASE_QVEL, self.dof_ids)

    def _state(self, x: torch.Tensor, base: ColumnMirror, joint_ids: torch.Tensor
               ) -> torch.Tensor:
        out = x.clone()
        out[:, :base.width] = base(x[:, :base.width])
        ids = joint_ids.to(x.device)
        out[:, ids] = self.joints.angles(x[:, ids])
        return out

    def action(self, actions: torch.Tensor) -> torch.Tensor:
        """(..., A) the mirrored robot's actions."""
        return self.actions.angles(actions)

    # -- observation groups ---------------------------------------------------------------
    def proprio(self, x: torch.Tensor) -> torch.Tensor:
        """(n, L·(3A + 6)) history of frames [q_rel, qd, gyro, gravity, last action]."""
        a = self.actions.perm.numel()
        frames = x.reshape(x.shape[0], -1, 3 * a + 6)
        q, qd, imu, act = frames.split([a, a, 6, a], dim=-1)
        out = torch.cat([self.actions.angles(q), self.actions.angles(qd), GYRO_GRAVITY(imu),
                         self.actions.angles(act)], dim=-1)
        return out.reshape(x.shape)

    def group(self, name: str, x: torch.Tensor) -> torch.Tensor:
        """The mirror of observation group ``name`` (n, D), term by term."""
        layout = self.env.observation_layout.get(name)
        if layout is None:
            return self._task(name, x)
        terms = self.env.task.observation_groups()[name].terms
        widths = [w for _, w in layout]
        if sum(widths) != x.shape[1]:
            raise ValueError(f"mirror of {name!r}: {x.shape[1]} columns, the env's layout "
                             f"{layout} has {sum(widths)}")
        chunks = x.split(widths, dim=1) if len(layout) > 1 else (x,)
        out = []
        for (term, _), chunk in zip(layout, chunks, strict=True):
            fn = terms[term].mirror
            out.append(fn(self, chunk) if fn is not None else self._task(name, chunk))
        return out[0] if len(out) == 1 else torch.cat(out, dim=1)

    def observations(self, obs: TensorDict) -> TensorDict:
        """Every group of ``obs`` mirrored (same keys and batch size)."""
        return TensorDict({k: self.group(k, v) for k, v in obs.items()},
                          batch_size=obs.batch_size, device=obs.device)

    def _task(self, group: str, x: torch.Tensor) -> torch.Tensor:
        out = self.env.task.mirror_observation(self.env, group, x)
        if out.shape != x.shape:
            raise ValueError(f"task {self.env.task.name!r}: mirror of {group!r} has shape "
                             f"{tuple(out.shape)}, not {tuple(x.shape)}")
        return out


# -- the mirrors of the env's observation terms (ObservationTermConfig.mirror) -------------
def unchanged(m: EnvMirror, x: torch.Tensor) -> torch.Tensor:
    """Columns the mirror leaves as they are (phase id, timers, battery)."""
    return x


def proprio_history(m: EnvMirror, x: torch.Tensor) -> torch.Tensor:
    """The proprio history (:meth:`EnvMirror.proprio`)."""
    return m.proprio(x)


def contact_bodies(m: EnvMirror, x: torch.Tensor) -> torch.Tensor:
    """(n, C) contact flags of the hands then feet: each body's partner's."""
    return x[:, m.contacts.to(x.device)]


def base_velocity(m: EnvMirror, x: torch.Tensor) -> torch.Tensor:
    """(n, 6) the free base's qvel (linear polar, angular axial)."""
    return BASE_QVEL(x)


def joint_scalars(m: EnvMirror, x: torch.Tensor) -> torch.Tensor:
    """(n, J) one value per joint (thermal): each joint's partner's."""
    return m.joints.scalars(x)
