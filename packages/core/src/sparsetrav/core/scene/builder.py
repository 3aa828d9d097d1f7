"""SceneBuilder: static world geometry on top of a ``mujoco.MjSpec``.

Terrain and task code build their worlds through this class so that only core
touches mujoco ("No task may call mujoco directly", DESIGN.md). It adds STATIC
geometry: geoms on the worldbody or on jointless bodies made with
:meth:`SceneBuilder.add_static_body`. Robots and anything that moves come in
through the ``MjSpec`` the builder wraps.

Conventions
    * Positions in metres, in the frame of the parent body (the world unless
      ``body=`` names a static body); quaternions MuJoCo's ``(w, x, y, z)``.
    * Every world geom goes in geom group :data:`WORLD_GEOM_GROUP` (0). Robot
      collision geoms use :data:`ROBOT_COLLISION_GROUP` (3), so lidar rays and
      contact filters can tell the world from the robot by group alone.
    * Geom, body and mesh names are unique within their kind; a repeat is a
      ``ValueError`` naming it at the call that adds it (not at compile time).
    * ``friction`` is MuJoCo's (sliding, torsional, rolling) triple; a single
      float sets the sliding coefficient and keeps MuJoCo's defaults for the rest.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from sparsetrav.core.scene.primitives import (
    as_vector3,
    frame_along,
    quat_from_matrix,
    z_to_axis_quat,
)

WORLD_GEOM_GROUP = 0
"""Geom group of all static world geometry added by the builder."""

ROBOT_COLLISION_GROUP = 3
"""Geom group the robot's collision geoms use (set by the robot model, not here)."""

_DEFAULT_FRICTION = (1.0, 0.005, 0.0001)  # MuJoCo's defaults: sliding, torsional, rolling
_WORLD_RGBA = (0.55, 0.55, 0.6, 1.0)


class SceneBuilder:
    """Adds static geometry to a ``mujoco.MjSpec`` (given, e.g. robot + floor, or new).

    Attributes:
        spec: the wrapped ``mujoco.MjSpec``; edited in place.
    """

    def __init__(self, spec: mujoco.MjSpec | None = None) -> None:
        self.spec = mujoco.MjSpec() if spec is None else spec
        self._names = {
            "geom": {g.name for g in self.spec.geoms if g.name},
            "body": {b.name for b in self.spec.bodies if b.name},
            "mesh": {m.name for m in self.spec.meshes if m.name},
        }

    # ------------------------------------------------------------------ queries
    @property
    def geom_names(self) -> tuple[str, ...]:
        """Names of all named geoms in the spec, in insertion order."""
        return tuple(g.name for g in self.spec.geoms if g.name)

    def compile(self) -> mujoco.MjModel:
        """Compile the spec into an ``MjModel`` (raises mujoco's ValueError on bad specs)."""
        return self.spec.compile()

    # ------------------------------------------------------------------- bodies
    def add_static_body(self, name: str, pos: Sequence[float] = (0.0, 0.0, 0.0),
                        quat: Sequence[float] | None = None, body: str | None = None) -> None:
        """A jointless (welded) body to group geoms under, e.g. one terrain's parts."""
        self._claim("body", name)
        parent = self._parent(body)
        parent.add_body(name=name, pos=as_vector3(pos, f"{name}: pos"),
                        quat=self._quat(name, quat))

    # -------------------------------------------------------------------- geoms
    def add_box(self, name: str, pos: Sequence[float], half_size: Sequence[float],
                quat: Sequence[float] | None = None, rgba: Sequence[float] | None = None,
                friction: float | Sequence[float] | None = None, body: str | None = None) -> None:
        """A box centred at ``pos`` [m] with half extents ``half_size`` [m] on its local axes."""
        size = self._positive(name, "half_size", half_size, 3)
        self._geom(name, mujoco.mjtGeom.mjGEOM_BOX, pos, quat, size, rgba, friction, body)

    def add_beam(self, name: str, p0: Sequence[float], p1: Sequence[float], half_width: float,
                 half_height: float, roll: float = 0.0, rgba: Sequence[float] | None = None,
                 friction: float | Sequence[float] | None = None, body: str | None = None) -> None:
        """A box whose long axis (local x) joins ``p0`` and ``p1`` [m]: slats, rails, posts.

        Its local y is horizontal before ``roll`` [rad, spin about the axis], see
        :func:`~sparsetrav.core.scene.primitives.frame_along`.
        """
        a, b = as_vector3(p0, f"{name}: p0"), as_vector3(p1, f"{name}: p1")
        rot = self._frame(name, b - a, roll)
        half_len = 0.5 * float(np.linalg.norm(b - a))
        size = self._positive(name, "half_width/half_height",
                              (half_len, half_width, half_height), 3)
        self._geom(name, mujoco.mjtGeom.mjGEOM_BOX, 0.5 * (a + b), quat_from_matrix(rot), size,
                   rgba, friction, body)

    def add_cylinder(self, name: str, p0: Sequence[float], p1: Sequence[float], radius: float,
                     rgba: Sequence[float] | None = None,
                     friction: float | Sequence[float] | None = None,
                     body: str | None = None) -> None:
        """A flat-ended cylinder of ``radius`` [m] whose axis runs from ``p0`` to ``p1`` [m]."""
        self._segment(name, mujoco.mjtGeom.mjGEOM_CYLINDER, p0, p1, radius, rgba, friction, body)

    def add_capsule(self, name: str, p0: Sequence[float], p1: Sequence[float], radius: float,
                    rgba: Sequence[float] | None = None,
                    friction: float | Sequence[float] | None = None,
                    body: str | None = None) -> None:
        """A capsule of ``radius`` [m]; ``p0``/``p1`` [m] are the centres of its end caps."""
        self._segment(name, mujoco.mjtGeom.mjGEOM_CAPSULE, p0, p1, radius, rgba, friction, body)

    def add_mesh(self, name: str, vertices: np.ndarray, faces: np.ndarray,
                 pos: Sequence[float] = (0.0, 0.0, 0.0), quat: Sequence[float] | None = None,
                 rgba: Sequence[float] | None = None,
                 friction: float | Sequence[float] | None = None, body: str | None = None) -> None:
        """A triangle mesh (e.g. from trimesh) registered as asset ``name`` and placed once.

        Args:
            vertices: (V, 3) float, metres, in the mesh's own frame.
            faces: (F, 3) int, indices into ``vertices``, counter-clockwise seen from outside.
            pos, quat: pose of the mesh frame in the parent frame.

        MuJoCo collides with the mesh's convex hull; rays (the lidar) hit its triangles.
        The compiled model moves the mesh into its own inertial frame, so the
        compiled ``geom_pos``/``geom_quat`` differ from ``pos``/``quat``; the
        vertices still end up where ``pos``/``quat`` put them.
        """
        verts = np.asarray(vertices, dtype=float)
        tris = np.asarray(faces)
        if verts.ndim != 2 or verts.shape[1] != 3 or len(verts) < 4:
            raise ValueError(f"{name}: vertices must have shape (V>=4, 3), got {verts.shape}")
        if (tris.ndim != 2 or tris.shape[1] != 3 or len(tris) < 4
                or not np.issubdtype(tris.dtype, np.integer)):
            raise ValueError(f"{name}: faces must be integers of shape (F>=4, 3), got "
                             f"{tris.dtype} {tris.shape}")
        if tris.min() < 0 or tris.max() >= len(verts):
            raise ValueError(f"{name}: faces index vertices 0..{len(verts) - 1}, "
                             f"got {tris.min()}..{tris.max()}")
        self._check_free("mesh", name)
        self._check_free("geom", name)
        as_vector3(pos, f"{name}: pos")  # fail before the asset is added, not after
        self._quat(name, quat)
        self._parent(body)
        mesh = self.spec.add_mesh(name=name)
        mesh.uservert = verts.ravel().tolist()
        mesh.userface = tris.astype(np.int64).ravel().tolist()
        # Static geoms never use the mesh's inertia; a shell inertia also accepts open meshes.
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
        self._claim("mesh", name)
        geom = self._geom(name, mujoco.mjtGeom.mjGEOM_MESH, pos, quat, None, rgba, friction, body)
        geom.meshname = name

    def add_floor(self, name: str = "floor", half_size: Sequence[float] = (0.0, 0.0, 0.05),
                  rgba: Sequence[float] | None = (0.35, 0.4, 0.45, 1.0),
                  friction: float | Sequence[float] | None = None) -> bool:
        """A ground plane at z = 0 unless the worldbody already has one; True if added.

        ``half_size`` is MuJoCo's plane size: x/y half extents [m] (0 = infinite)
        and the rendering grid spacing [m].
        """
        if any(g.type == mujoco.mjtGeom.mjGEOM_PLANE for g in self.spec.worldbody.geoms):
            return False
        size = np.asarray(half_size, dtype=float)
        if size.shape != (3,) or np.any(size < 0) or size[2] <= 0:
            raise ValueError(f"{name}: half_size must be (x >= 0, y >= 0, grid > 0), got "
                             f"{half_size!r}")
        self._geom(name, mujoco.mjtGeom.mjGEOM_PLANE, (0.0, 0.0, 0.0), None, size, rgba,
                   friction, None)
        return True

    # ---------------------------------------------------------------- internals
    def _segment(self, name, geom_type, p0, p1, radius, rgba, friction, body) -> None:
        a, b = as_vector3(p0, f"{name}: p0"), as_vector3(p1, f"{name}: p1")
        length = float(np.linalg.norm(b - a))
        if length < 1e-9:
            raise ValueError(f"{name}: p0 and p1 coincide; a segment needs two distinct points")
        r = self._positive(name, "radius", (radius,), 1)[0]
        self._geom(name, geom_type, 0.5 * (a + b), z_to_axis_quat(b - a), (r, 0.5 * length, 0.0),
                   rgba, friction, body)

    def _geom(self, name, geom_type, pos, quat, size, rgba, friction, body):
        self._check_free("geom", name)
        parent = self._parent(body)
        geom = parent.add_geom(name=name, type=geom_type, pos=as_vector3(pos, f"{name}: pos"),
                               quat=self._quat(name, quat), group=WORLD_GEOM_GROUP,
                               rgba=self._rgba(name, rgba), friction=self._friction(name, friction))
        if size is not None:
            geom.size = np.asarray(size, dtype=float)
        self._claim("geom", name)
        return geom

    def _parent(self, body: str | None):
        if body is None:
            return self.spec.worldbody
        found = self.spec.body(body)
        if found is None:
            raise ValueError(f"body={body!r} is not in the spec; add it with add_static_body first")
        return found

    def _check_free(self, kind: str, name: str) -> None:
        if not isinstance(name, str) or not name:
            raise ValueError(f"a {kind} needs a non-empty string name, got {name!r}")
        if name in self._names[kind]:
            raise ValueError(f"duplicate {kind} name {name!r}: every {kind} name must be unique "
                             "(give terrains distinct name prefixes)")

    def _claim(self, kind: str, name: str) -> None:
        self._check_free(kind, name)
        self._names[kind].add(name)

    @staticmethod
    def _frame(name, axis, roll) -> np.ndarray:
        if np.linalg.norm(axis) < 1e-9:
            raise ValueError(f"{name}: p0 and p1 coincide; a beam needs two distinct points")
        return frame_along(axis, roll)

    @staticmethod
    def _positive(name, field, values, n) -> np.ndarray:
        arr = np.asarray(values, dtype=float).ravel()
        if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise ValueError(f"{name}: {field} must be {n} positive number(s) [m], got {values!r}")
        return arr

    @staticmethod
    def _quat(name, quat) -> np.ndarray:
        if quat is None:
            return np.array([1.0, 0.0, 0.0, 0.0])
        q = np.asarray(quat, dtype=float)
        if q.shape != (4,) or not np.all(np.isfinite(q)) or np.linalg.norm(q) < 1e-12:
            raise ValueError(f"{name}: quat must be 4 finite numbers (w, x, y, z), not all zero, "
                             f"got {quat!r}")
        return q / np.linalg.norm(q)

    @staticmethod
    def _rgba(name, rgba) -> np.ndarray:
        c = np.asarray(_WORLD_RGBA if rgba is None else rgba, dtype=float)
        if c.shape != (4,) or np.any(c < 0) or np.any(c > 1):
            raise ValueError(f"{name}: rgba must be 4 numbers in [0, 1], got {rgba!r}")
        return c

    @staticmethod
    def _friction(name, friction) -> np.ndarray:
        if friction is None:
            return np.array(_DEFAULT_FRICTION)
        f = np.atleast_1d(np.asarray(friction, dtype=float))
        if f.shape == (1,):
            f = np.array([f[0], *_DEFAULT_FRICTION[1:]])
        if f.shape != (3,) or np.any(f < 0):
            raise ValueError(f"{name}: friction must be a sliding coefficient >= 0 or a "
                             f"(sliding, torsional, rolling) triple, got {friction!r}")
        return f
