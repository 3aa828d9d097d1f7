"""Robot colliders: vendor primitives, world-only limb capsules, and their visual copies.

- The vendor's primitives (base sphere, two torso boxes, head sphere, sole + toe
  boxes per foot) minus the vendor hand spheres, which the hooks replace. Added,
  world-only: capsules on thigh, shank, upper arm, elbow link and forearm,
  because the vendor set has nothing between pelvis and foot or along the arm,
  so knees and forearms would pass through bars during jump-up, brachiation and
  ducking.
- Collision bits (MuJoCo's rule: two geoms collide if contype of one AND
  conaffinity of the other is non-zero). World geoms keep MuJoCo's default
  (1, 1). Robot primitives, hooks and lidar: contype 4, conaffinity 5, so they
  hit the world and each other (feet, hooks against the torso). Limb capsules:
  contype 0, conaffinity 1, so they hit the world only: they overlap each other
  at the joints, and self-contact between limbs is not worth the solver cost.
- Geom groups: robot colliders 3, visual copies 1 (E1R 2), world 0. Names follow
  naming.py so a backend can classify contacts as hand / foot / body.
"""

from __future__ import annotations

import mujoco

from . import naming
from .config import PM01ModelConfig
from .facts import PM01Facts

COLLIDER_GROUP = 3
VISUAL_GROUP = 1
SENSOR_VISUAL_GROUP = 2

_SELF_CONTYPE, _SELF_CONAFFINITY = 4, 5
_WORLD_ONLY_CONTYPE, _WORLD_ONLY_CONAFFINITY = 0, 1

# limb -> (from, to, radius) in its link frame, m. Endpoints follow the next joint
# origin in the data file (the forearm's follows the roll axis); radii are rough
# fits to the vendor mesh widths.
_LIMB_CAPSULES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float], float]] = {
    "thigh": ((-0.005, 0.0, -0.06), (-0.024, 0.0, -0.21), 0.05),
    "shank": ((-0.004, 0.0, -0.06), (-0.024, 0.0, -0.32), 0.045),
    "upper_arm": ((0.0, 0.0, -0.02), (0.0, 0.0, -0.09), 0.04),
    "elbow": ((0.004, 0.0, -0.02), (0.012, 0.0, -0.13), 0.035),
    "forearm": ((0.0, 0.0, -0.02), (0.019, 0.0, -0.088), 0.033),
}
_CAPSULE_LINKS = {
    "thigh": "LINK_HIP_YAW",
    "shank": "LINK_KNEE_PITCH",
    "upper_arm": "LINK_SHOULDER_YAW",
    "elbow": "LINK_ELBOW_PITCH",
    "forearm": "LINK_ELBOW_YAW",
}


def _side_of(link_name: str) -> str | None:
    return link_name[-1] if link_name[-2:] in ("_L", "_R") else None


def add_collider(
    body: mujoco.MjsBody,
    cfg: PM01ModelConfig,
    *,
    name: str,
    kind: mujoco.mjtGeom,
    size: list[float],
    pos: list[float] | None = None,
    quat: list[float] | None = None,
    fromto: list[float] | None = None,
    world_only: bool = False,
    friction: tuple[float, float, float] | None = None,
    density: float | None = None,
    mass: float | None = None,
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0),
    visual_group: int = VISUAL_GROUP,
) -> mujoco.MjsGeom:
    geom = body.add_geom()
    geom.name = name
    geom.type = kind
    geom.size[: len(size)] = size
    if fromto is not None:
        geom.fromto = fromto
    if pos is not None:
        geom.pos = pos
    if quat is not None:
        geom.quat = quat
    geom.group = COLLIDER_GROUP
    geom.contype, geom.conaffinity = (
        (_WORLD_ONLY_CONTYPE, _WORLD_ONLY_CONAFFINITY)
        if world_only
        else (_SELF_CONTYPE, _SELF_CONAFFINITY)
    )
    geom.friction = list(friction or cfg.robot_friction)
    if density is not None:
        geom.density = density
    if mass is not None:
        geom.mass = mass
    if cfg.with_visuals:
        vis = body.add_geom()
        vis.name = f"vis_{name}"
        vis.type = kind
        vis.size = geom.size
        if fromto is not None:
            vis.fromto = fromto
        vis.pos, vis.quat = geom.pos, geom.quat
        vis.group = visual_group
        vis.contype = vis.conaffinity = 0
        vis.mass = 0.0
        vis.density = 0.0
        vis.rgba = list(rgba)
    return geom


_GEOM_TYPES = {
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
}


def _primitive_geom_name(link: str, kind: str, index: int) -> str:
    if link.startswith("LINK_ANKLE_ROLL_"):
        prefix = naming.FOOT_GEOM_PREFIX[link[-1]]
        return f"{prefix}{'sole' if index == 0 else 'toe'}"
    short = link.removeprefix("LINK_").lower()
    return f"{naming.BODY_GEOM_PREFIX}{short}_{kind}{index}"


def add_primitives(body: mujoco.MjsBody, facts: PM01Facts, cfg: PM01ModelConfig) -> None:
    for i, prim in enumerate(facts.collision_primitives.get(body.name, ())):
        add_collider(
            body,
            cfg,
            name=_primitive_geom_name(body.name, prim.kind, i),
            kind=_GEOM_TYPES[prim.kind],
            size=list(prim.size),
            pos=list(prim.pos_m),
            quat=list(prim.quat_wxyz),
        )


def add_limb_capsule(body: mujoco.MjsBody, cfg: PM01ModelConfig) -> None:
    side = _side_of(body.name)
    for limb, link_stem in _CAPSULE_LINKS.items():
        if side and body.name == f"{link_stem}_{side}":
            start, end, radius = _LIMB_CAPSULES[limb]
            add_collider(
                body,
                cfg,
                name=f"{naming.BODY_GEOM_PREFIX}{limb}_{side.lower()}",
                kind=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[radius],
                fromto=[*start, *end],
                world_only=True,
            )
