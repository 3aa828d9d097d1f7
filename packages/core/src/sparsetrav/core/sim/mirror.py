"""The robot's left/right mirror (reflection through the world x-z plane, y -> -y).

Joints pair by name: the side token (``L``/``R``, ``LEFT``/``RIGHT``) swapped and
index tokens (``J07``) ignored, so ``J01_HIP_ROLL_L`` pairs with ``J07_HIP_ROLL_R``;
a name without a side token is its own partner (waist yaw). Signs come from the
joint axes at the model's reference pose: a reflection ``M = diag(1, -1, 1)``
turns a rotation by ``q`` about axis ``a`` into a rotation by ``q`` about
``-M a`` (rotations are axial vectors), so the partner's angle is ``+q`` when
its axis is ``-M a`` (pitch joints) and ``-q`` when it is ``M a`` (roll, yaw).
The partner's anchor must be the mirrored anchor; anything else is refused.

Frame conventions of a mirrored state: polar vectors (positions, linear
velocities, gravity) map by ``M``, axial vectors (angular velocities) by
``-M``, a unit quaternion (w, x, y, z) to (w, -x, y, -z).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

POLAR = (1.0, -1.0, 1.0)
"""Per-axis factors of a mirrored polar vector (x, y, z)."""
AXIAL = (-1.0, 1.0, -1.0)
"""Per-axis factors of a mirrored axial vector (angular velocity, torque)."""
QUAT = (1.0, -1.0, 1.0, -1.0)
"""Per-component factors of a mirrored unit quaternion (w, x, y, z)."""

_SIDES = {"L": "R", "R": "L", "LEFT": "RIGHT", "RIGHT": "LEFT"}
_INDEX = re.compile(r"[A-Za-z]?\d+")


def _key(name: str, swap: bool) -> tuple[tuple[str, ...], bool]:
    """(name tokens without index tokens, side swapped if ``swap``; has a side token)."""
    tokens, sided = [], False
    for tok in name.split("_"):
        up = tok.upper()
        if up in _SIDES:
            sided = True
            tokens.append(_SIDES[up] if swap else up)
        elif not _INDEX.fullmatch(tok):
            tokens.append(up)
    return tuple(tokens), sided


def mirror_partners(names: list[str] | tuple[str, ...]) -> list[int]:
    """Index of each name's mirror partner in ``names`` (itself without a side token)."""
    index = {_key(n, swap=False)[0]: i for i, n in enumerate(names)}
    out = []
    for i, name in enumerate(names):
        key, sided = _key(name, swap=True)
        if not sided:
            out.append(i)
        elif key in index:
            out.append(index[key])
        else:
            raise ValueError(f"{name!r} has no mirror partner among {list(names)}")
    return out


@dataclass(frozen=True)
class JointMirror:
    """Mirror of per-joint values: ``mirrored[..., i] = sign[i] * x[..., perm[i]]``.

    Attributes: names (J,), perm (J,) long, sign (J,) float64 (+1 or -1).
    """

    names: tuple[str, ...]
    perm: torch.Tensor
    sign: torch.Tensor

    def angles(self, x: torch.Tensor) -> torch.Tensor:
        """(..., J) joint angles, velocities or actions of the mirrored robot."""
        return x[..., self.perm.to(x.device)] * self.sign.to(x.device, x.dtype)

    def scalars(self, x: torch.Tensor) -> torch.Tensor:
        """(..., J) per-joint magnitudes (temperatures, gains): permuted, never negated."""
        return x[..., self.perm.to(x.device)]

    def subset(self, ids: torch.Tensor | list[int]) -> JointMirror:
        """The mirror restricted to joints ``ids`` (closed under pairing), in that order."""
        ids = [int(i) for i in ids]
        where = {j: k for k, j in enumerate(ids)}
        missing = [self.names[int(self.perm[j])] for j in ids if int(self.perm[j]) not in where]
        if missing:
            raise ValueError(f"joints {missing} are partners of selected joints but not selected")
        perm = torch.tensor([where[int(self.perm[j])] for j in ids])
        return JointMirror(tuple(self.names[j] for j in ids), perm, self.sign[ids].clone())


def joint_mirror(model: mujoco.MjModel, joint_names: tuple[str, ...] | list[str],
                 tol: float = 1e-3, axis_tol: float = 0.01) -> JointMirror:
    """The :class:`JointMirror` of hinge joints ``joint_names`` of a compiled ``model``.

    Axes and anchors are taken at ``qpos0`` with the floating base at the origin; a
    partner whose anchor is more than ``tol`` [m] from the mirrored anchor, or whose
    axis is more than ``axis_tol`` [rad] from both ``M a`` and ``-M a``, is refused. The
    PM-01's elbow pitch axes are 0.31 deg from mirrored (CAD numbers), hence 0.01 rad.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names]
    if min(ids) < 0:
        missing = [n for n, i in zip(joint_names, ids, strict=True) if i < 0]
        raise ValueError(f"joints {missing} are not in the model")
    polar = np.array(POLAR)
    perm = mirror_partners(joint_names)
    sign = []
    for i, p in enumerate(perm):
        a, b = ids[i], ids[p]
        if np.abs(data.xanchor[b] - polar * data.xanchor[a]).max() > tol:
            raise ValueError(f"{joint_names[p]} is not at the mirrored anchor of "
                             f"{joint_names[i]}: {data.xanchor[b]} vs {data.xanchor[a]}")
        cos = float(np.dot(data.xaxis[b], polar * data.xaxis[a]))
        if cos < -np.cos(axis_tol):
            sign.append(1.0)
        elif cos > np.cos(axis_tol):
            sign.append(-1.0)
        else:
            raise ValueError(f"{joint_names[p]}'s axis {data.xaxis[b]} is not the mirrored axis "
                             f"of {joint_names[i]} ({data.xaxis[a]}) up to sign")
    return JointMirror(tuple(joint_names), torch.tensor(perm),
                       torch.tensor(sign, dtype=torch.float64))


def mirror_vectors(x: torch.Tensor, factors: tuple[float, ...] = POLAR) -> torch.Tensor:
    """(..., k·3) consecutive 3-vectors (or 4-quaternions with :data:`QUAT`) mirrored."""
    f = torch.tensor(factors, dtype=x.dtype, device=x.device)
    return (x.reshape(*x.shape[:-1], -1, len(factors)) * f).reshape(x.shape)


@dataclass(frozen=True)
class ColumnMirror:
    """A mirror that trades and negates columns of the last axis: a signed permutation,
    ``out[..., i] = sign[i] * x[..., perm[i]]``, where each pair in ``swap`` trades places
    and each *output* column in ``negate`` changes sign; every other column is kept.

    ``width`` is the number of columns it covers (at least one past the largest index
    named), which places it when several are joined (:meth:`join`); applied to a wider
    tensor the columns beyond are kept too. Multiplying by ±1 is exact, so a mirror
    written this way is bit-identical to slicing, negating and concatenating by hand.
    """

    negate: tuple[int, ...] = ()
    swap: tuple[tuple[int, int], ...] = ()
    width: int = 0

    def __post_init__(self) -> None:
        named = [*self.negate, *(i for pair in self.swap for i in pair)]
        if any(i < 0 for i in named):
            raise ValueError(f"ColumnMirror: negative column index in {named}")
        touched = [i for pair in self.swap for i in pair]
        if len(set(touched)) != len(touched):
            raise ValueError(f"ColumnMirror: a column is in more than one swap pair {self.swap}")
        object.__setattr__(self, "width", max([self.width, *(i + 1 for i in named)]))

    @classmethod
    def vectors(cls, factors: tuple[float, ...] = POLAR, count: int = 1) -> ColumnMirror:
        """``count`` consecutive vectors mirrored by ``factors`` (:data:`POLAR`, :data:`AXIAL`,
        :data:`QUAT`), as :func:`mirror_vectors` does."""
        k = len(factors)
        return cls(negate=tuple(v * k + i for v in range(count) for i, f in enumerate(factors)
                                if f < 0), width=k * count)

    @classmethod
    def join(cls, *parts: ColumnMirror | int) -> ColumnMirror:
        """The parts side by side, in order; an int ``n`` is ``n`` columns kept as they are."""
        negate, swap, offset = [], [], 0
        for part in parts:
            if isinstance(part, int):
                offset += part
                continue
            negate += [offset + i for i in part.negate]
            swap += [(offset + i, offset + j) for i, j in part.swap]
            offset += part.width
        return cls(negate=tuple(negate), swap=tuple(swap), width=offset)

    def tables(self, width: int, device=None, dtype=torch.float64
               ) -> tuple[torch.Tensor, torch.Tensor]:
        """(width,) long ``perm`` and (width,) ``sign`` of the signed permutation."""
        if width < self.width:
            raise ValueError(f"ColumnMirror of {self.width} columns applied to {width}")
        perm = list(range(width))
        for i, j in self.swap:
            perm[i], perm[j] = j, i
        sign = torch.ones(width, dtype=dtype, device=device)
        sign[list(self.negate)] = -1.0
        return torch.tensor(perm, device=device), sign

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        """(..., D) ``x`` mirrored (a new tensor)."""
        perm, sign = self.tables(x.shape[-1], x.device, x.dtype)
        return x[..., perm] * sign
