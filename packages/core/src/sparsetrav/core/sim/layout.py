"""Names, ids and addresses of a compiled model, as plain Python and numpy.

Tasks and sensors look things up here instead of touching a ``mujoco.MjModel``,
so that the same task code runs on every backend.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field

import mujoco
import numpy as np


class LayoutError(KeyError):
    def __str__(self) -> str:
        return str(self.args[0])


def _names(model: mujoco.MjModel, objtype: mujoco.mjtObj, count: int) -> tuple[str, ...]:
    return tuple(mujoco.mj_id2name(model, objtype, i) or "" for i in range(count))


@dataclass(frozen=True)
class ModelLayout:
    """Sizes, names and addresses of one compiled model (identical for every env)."""

    nq: int
    nv: int
    nu: int
    nbody: int
    ngeom: int
    nsite: int
    nsensordata: int
    timestep: float  # [s]
    body_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    geom_names: tuple[str, ...]
    site_names: tuple[str, ...]
    sensor_names: tuple[str, ...]
    actuator_names: tuple[str, ...]
    keyframe_names: tuple[str, ...]
    jnt_type: np.ndarray  # (njnt,) mjtJoint
    jnt_qposadr: np.ndarray  # (njnt,)
    jnt_dofadr: np.ndarray  # (njnt,)
    jnt_range: np.ndarray  # (njnt, 2) [rad or m]
    jnt_bodyid: np.ndarray  # (njnt,)
    geom_bodyid: np.ndarray  # (ngeom,)
    geom_group: np.ndarray  # (ngeom,)
    body_rootid: np.ndarray  # (nbody,)
    sensor_adr: np.ndarray  # (nsensor,)
    sensor_dim: np.ndarray  # (nsensor,)
    actuator_trnid: np.ndarray = field(repr=False, default=None)  # (nu,) joint of each actuator

    @classmethod
    def from_model(cls, m: mujoco.MjModel) -> ModelLayout:
        o = mujoco.mjtObj
        return cls(
            nq=m.nq, nv=m.nv, nu=m.nu, nbody=m.nbody, ngeom=m.ngeom, nsite=m.nsite,
            nsensordata=m.nsensordata, timestep=float(m.opt.timestep),
            body_names=_names(m, o.mjOBJ_BODY, m.nbody),
            joint_names=_names(m, o.mjOBJ_JOINT, m.njnt),
            geom_names=_names(m, o.mjOBJ_GEOM, m.ngeom),
            site_names=_names(m, o.mjOBJ_SITE, m.nsite),
            sensor_names=_names(m, o.mjOBJ_SENSOR, m.nsensor),
            actuator_names=_names(m, o.mjOBJ_ACTUATOR, m.nu),
            keyframe_names=_names(m, o.mjOBJ_KEY, m.nkey),
            jnt_type=m.jnt_type.copy(), jnt_qposadr=m.jnt_qposadr.copy(),
            jnt_dofadr=m.jnt_dofadr.copy(), jnt_range=m.jnt_range.copy(),
            jnt_bodyid=m.jnt_bodyid.copy(),
            geom_bodyid=m.geom_bodyid.copy(), geom_group=m.geom_group.copy(),
            body_rootid=m.body_rootid.copy(),
            sensor_adr=m.sensor_adr.copy(), sensor_dim=m.sensor_dim.copy(),
            actuator_trnid=m.actuator_trnid[:, 0].copy(),
        )

    # -- lookups with errors that say what exists -------------------------
    @staticmethod
    def _find(kind: str, names: tuple[str, ...], name: str) -> int:
        try:
            return names.index(name)
        except ValueError:
            close = difflib.get_close_matches(name, [n for n in names if n], n=3)
            hint = f"; closest: {', '.join(close)}" if close else ""
            raise LayoutError(f"no {kind} named {name!r} in the model{hint}") from None

    def body(self, name: str) -> int:
        return self._find("body", self.body_names, name)

    def joint(self, name: str) -> int:
        return self._find("joint", self.joint_names, name)

    def geom(self, name: str) -> int:
        return self._find("geom", self.geom_names, name)

    def site(self, name: str) -> int:
        return self._find("site", self.site_names, name)

    def keyframe(self, name: str) -> int:
        return self._find("keyframe", self.keyframe_names, name)

    def sensor_slice(self, name: str) -> slice:
        i = self._find("sensor", self.sensor_names, name)
        adr = int(self.sensor_adr[i])
        return slice(adr, adr + int(self.sensor_dim[i]))

    def floating_base_body(self) -> int:
        """The body of the first free joint (the robot's base), or -1 without one."""
        free = np.flatnonzero(self.jnt_type == mujoco.mjtJoint.mjJNT_FREE)
        return int(self.jnt_bodyid[free[0]]) if free.size else -1

    def qpos_index(self, joint_names: tuple[str, ...] | list[str]) -> np.ndarray:
        return np.array([self.jnt_qposadr[self.joint(n)] for n in joint_names], dtype=np.int64)

    def dof_index(self, joint_names: tuple[str, ...] | list[str]) -> np.ndarray:
        return np.array([self.jnt_dofadr[self.joint(n)] for n in joint_names], dtype=np.int64)
