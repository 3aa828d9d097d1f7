"""How many contacts and constraint rows the Warp backend allocates, and what overflows mean.

mujoco_warp allocates contacts (``nconmax`` per world, pooled over all worlds)
and constraint rows (``njmax`` per world) once, in ``make_data``. Rows beyond
``njmax`` are dropped: the physics goes on, silently wrong for that world. Its
own default for a model without height fields is 64 rows, which the PM-01
exceeds as soon as both box feet touch the ground with friction loss on every
dof (found by the jump_up parity test: ``nefc overflow``, then a 3 m qpos gap to
the CPU backend). So ``sim.njmax = 0`` here means a bound derived from the
model instead: every dof's friction loss, every limit and equality, and
``nconmax`` contacts at the cone's rows per contact.

An overflow is sticky per world until that world is reset
(``Data.overflow``); the backend collects the flags on the device without a
host sync and raises, naming the setting to raise, when it checks them.
"""

from __future__ import annotations

import mujoco
import numpy as np

# Contacts per world when sim.nconmax = 0: mujoco_warp 4.0's own default for models
# without height fields, flex or SDF geoms (ours: primitives and meshes).
DEFAULT_NCONMAX = 48

# mujoco_warp.OverflowType bits that mean a buffer was too small (not a solver
# iteration limit) and the setting that sizes it.
_NEFC, _NJMAX_NNZ, _BROADPHASE, _NARROWPHASE, _CCD, _HFIELD = (1 << 0, 1 << 1, 1 << 2, 1 << 3,
                                                               1 << 4, 1 << 5)
CAPACITY_BITS = _NEFC | _NJMAX_NNZ | _BROADPHASE | _NARROWPHASE | _CCD | _HFIELD

# Check the collected flags every this many physics steps: reading them is a host
# sync on a GPU, so not after every substep.
CHECK_EVERY = 100

# Rows of one equality constraint by type (connect 3, weld 6, joint/tendon 1, ...).
_EQ_ROWS = {mujoco.mjtEq.mjEQ_CONNECT: 3, mujoco.mjtEq.mjEQ_WELD: 6}


def rows_per_contact(model: mujoco.MjModel) -> int:
    """Constraint rows of the largest contact: pyramidal 2(condim-1), elliptic condim."""
    dims = [int(model.geom_condim.max())] if model.ngeom else [3]
    if model.npair:
        dims.append(int(model.pair_dim.max()))
    condim = max(dims)
    if condim == 1:
        return 1
    return condim if model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else 2 * (condim - 1)


def default_njmax(model: mujoco.MjModel, nconmax: int) -> int:
    """Constraint rows per world that the model can need with ``nconmax`` contacts."""
    friction = model.nv + model.ntendon  # DR may give every dof friction loss
    limits = int(np.count_nonzero(model.jnt_limited)) + int(np.count_nonzero(
        model.tendon_limited))
    equality = sum(_EQ_ROWS.get(int(t), 1) for t in model.eq_type)
    rows = friction + limits + equality + nconmax * rows_per_contact(model)
    return int(-(-rows // 16) * 16)  # whole 16-row tiles


def overflow_message(bits: int, worlds: list[int], nconmax: int, njmax: int) -> str:
    """What overflowed in which worlds, and the ``sim.*`` setting that fixes it."""
    fixes = []
    if bits & (_NEFC | _NJMAX_NNZ):
        fixes.append(f"constraint rows: raise sim.njmax (now {njmax}), e.g. "
                     f"sim.njmax={2 * njmax}")
    if bits & (_BROADPHASE | _NARROWPHASE | _CCD | _HFIELD):
        fixes.append(f"contacts: raise sim.nconmax (now {nconmax} per world), e.g. "
                     f"sim.nconmax={2 * nconmax}, and sim.njmax with it")
    return (f"MuJoCo Warp buffers overflowed in worlds {worlds[:8]} (mujoco_warp dropped "
            f"what did not fit, so their physics is wrong): {'; '.join(fixes)}")
