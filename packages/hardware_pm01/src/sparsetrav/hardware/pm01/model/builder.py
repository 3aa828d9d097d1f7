"""Build the PM-01 with hook hands and a head E1R as a ``mujoco.MjSpec``, in code.

Every number comes from ``data/pm01.json`` (vendor URDF/MJCF, see its sources)
except the hooks (hooks.py) and the lidar (e1r_mount.py).

Choices and why:

- dt 0.005 s (200 Hz), implicitfast: the project's physics rate; implicitfast
  integrates joint damping implicitly, which keeps 0.6 N*m*s/rad damping and the
  ~0.04 kg*m^2 armature stable at this step.
- elliptic friction cones: the hooks hang on line-like contacts with a bar, and
  elliptic cones do not creep the way pyramidal ones do under sustained load.
- Colliders, collision bits, geom groups: see colliders.py.
- Inertia: full vendor tensors via ``fullinertia`` (MuJoCo diagonalises). The 1 g
  dummy frames (LINK_FOOT_*, LINK_ELBOW_END_*) become massless sites.
- Actuators: one ``motor`` per hinge, gear 1, ctrlrange = +-effort limit, in the
  vendor joint order: the torque is computed outside MuJoCo.
"""

from __future__ import annotations

import mujoco
import numpy as np

from . import naming
from .colliders import SENSOR_VISUAL_GROUP, add_collider, add_limb_capsule, add_primitives
from .config import PM01ModelConfig
from .facts import JOINT_NAMES, LinkFacts, PM01Facts, load_pm01_facts
from .hooks import hook_boxes


def hook_frame(facts: PM01Facts, side: str) -> tuple[np.ndarray, np.ndarray]:
    """Hook origin (m) and rotation matrix in LINK_ELBOW_YAW_<side>.

    Origin: the point of the forearm-roll axis level with the vendor end frame, so
    the release turn spins the plate about its own centreline (the end frame itself
    sits 29 mm off the axis, toward the body; a plate there would swing sideways
    while turning). Axes: z along the
    roll axis toward the elbow, y the plate normal (as close to the link's y as the
    axis allows), x = y cross z (forward at the zero pose).
    """
    roll = facts.joint("J17_ELBOW_YAW_L" if side == "L" else "J22_ELBOW_YAW_R")
    axis = np.asarray(roll.axis, dtype=float)
    axis /= np.linalg.norm(axis)
    end = np.asarray(facts.link(f"LINK_ELBOW_END_{side}").joint.origin_m, dtype=float)
    origin = float(end @ axis) * axis
    normal = np.array([0.0, 1.0, 0.0]) - axis[1] * axis
    normal /= np.linalg.norm(normal)
    forward = np.cross(normal, axis)
    return origin, np.column_stack([forward, normal, axis])


def _mat_to_quat(mat: np.ndarray) -> list[float]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(mat, dtype=float).ravel())
    return quat.tolist()


def _add_link_body(parent: mujoco.MjsBody, link: LinkFacts, cfg: PM01ModelConfig) -> mujoco.MjsBody:
    body = parent.add_body()
    body.name = link.name
    body.pos = list(link.joint.origin_m)
    body.mass = link.mass_kg
    body.ipos = list(link.com_m)
    body.fullinertia = link.inertia.mujoco_fullinertia()
    body.explicitinertial = True
    j = link.joint
    if j.kind == "free":
        free = body.add_freejoint()
        free.name = naming.FREE_JOINT
    else:
        hinge = body.add_joint()
        hinge.name = j.name
        hinge.type = mujoco.mjtJoint.mjJNT_HINGE
        hinge.axis = list(j.axis)
        hinge.range = list(j.range_rad)
        hinge.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        hinge.armature = j.armature_kgm2
        hinge.damping = [j.damping_Nms_rad, 0.0, 0.0]  # linear term only
        hinge.frictionloss = j.frictionloss_Nm
        hinge.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        hinge.actfrcrange = [-j.effort_limit_Nm, j.effort_limit_Nm]
    return body


def _add_hook(forearm: mujoco.MjsBody, facts: PM01Facts, cfg: PM01ModelConfig) -> None:
    side = forearm.name[-1]
    origin, rot = hook_frame(facts, side)
    hook = forearm.add_body()
    hook.name = naming.HOOK_BODIES[side]
    hook.pos = origin.tolist()
    hook.quat = _mat_to_quat(rot)
    # No explicit inertial: MuJoCo sums the steel boxes' mass and inertia.
    hook.explicitinertial = False
    for box in hook_boxes(cfg.hook):
        add_collider(
            hook,
            cfg,
            name=f"{naming.HOOK_GEOM_PREFIX[side]}{box.name}",
            kind=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(box.half_size_m),
            pos=list(box.pos_m),
            friction=cfg.hook_friction,
            density=cfg.hook.density_kg_m3,
            rgba=(0.75, 0.75, 0.8, 1.0),
        )
    site = hook.add_site()
    site.name = f"hook_{side.lower()}"


def _add_lidar(head: mujoco.MjsBody, cfg: PM01ModelConfig) -> None:
    mount = cfg.mount
    lidar = head.add_body()
    lidar.name = naming.LIDAR_BODY
    lidar.pos = list(mount.pos_m)
    lidar.quat = list(mount.quat_wxyz)
    lidar.explicitinertial = False
    add_collider(
        lidar,
        cfg,
        name=f"{naming.BODY_GEOM_PREFIX}e1r_housing",
        kind=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.5 * s for s in mount.size_m],
        pos=list(mount.housing_centre_m),
        mass=mount.mass_kg,
        rgba=(0.15, 0.15, 0.18, 1.0),
        visual_group=SENSOR_VISUAL_GROUP,
    )
    site = lidar.add_site()
    site.name = naming.LIDAR_SITE


def _add_frame_sites(body: mujoco.MjsBody, children: list[LinkFacts]) -> None:
    # Vendor 1 g dummy frames: kept as sites (no mass) at the same place.
    for link in children:
        site = body.add_site()
        site.name = link.name
        site.pos = list(link.joint.origin_m)


def _add_sensors(spec: mujoco.MjSpec, cfg: PM01ModelConfig) -> None:
    for name, kind in zip(
        naming.IMU_SENSORS,
        (
            mujoco.mjtSensor.mjSENS_FRAMEQUAT,
            mujoco.mjtSensor.mjSENS_GYRO,
            mujoco.mjtSensor.mjSENS_ACCELEROMETER,
        ),
        strict=True,
    ):
        sensor = spec.add_sensor()
        sensor.name = name
        sensor.type = kind
        sensor.objtype = mujoco.mjtObj.mjOBJ_SITE
        sensor.objname = naming.IMU_SITE
    limbs = {
        "foot_l": naming.FOOT_BODIES["L"],
        "foot_r": naming.FOOT_BODIES["R"],
    }
    if cfg.with_hooks:
        limbs |= {"hand_l": naming.HOOK_BODIES["L"], "hand_r": naming.HOOK_BODIES["R"]}
    for limb, body in limbs.items():
        sensor = spec.add_sensor()
        sensor.name = naming.CONTACT_SENSORS[limb]
        sensor.type = mujoco.mjtSensor.mjSENS_CONTACT
        sensor.objtype = mujoco.mjtObj.mjOBJ_BODY
        sensor.objname = body
        # intprm = (data fields: found | force, reduction: netforce, number of slots)
        sensor.intprm[:3] = [1 | 2, 3, 1]


def _add_actuators(spec: mujoco.MjSpec, facts: PM01Facts) -> None:
    for name in JOINT_NAMES:
        joint = facts.joint(name)
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_motor()
        act.gear[0] = 1.0
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-joint.effort_limit_Nm, joint.effort_limit_Nm]


def build_pm01_spec(cfg: PM01ModelConfig | None = None) -> mujoco.MjSpec:
    """The robot alone (no floor), with a ``stand`` keyframe, as an editable MjSpec."""
    cfg = cfg or PM01ModelConfig()
    facts = load_pm01_facts()
    spec = mujoco.MjSpec()
    spec.modelname = "pm01_hooks_e1r"
    spec.option.timestep = cfg.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.compiler.degree = False

    bodies: dict[str, mujoco.MjsBody] = {}
    for link in facts.links:
        if link.is_dummy_frame:
            continue
        parent = spec.worldbody if link.parent is None else bodies[link.parent]
        body = _add_link_body(parent, link, cfg)
        bodies[link.name] = body
        add_primitives(body, facts, cfg)
        if cfg.with_limb_capsules:
            add_limb_capsule(body, cfg)
    for name, body in bodies.items():
        _add_frame_sites(
            body, [lk for lk in facts.links if lk.is_dummy_frame and lk.parent == name]
        )

    imu = bodies[naming.BASE_BODY].add_site()
    imu.name = naming.IMU_SITE
    imu.pos = list(facts.imu_in_base_m)
    if cfg.with_hooks:
        for side in ("L", "R"):
            _add_hook(bodies[f"LINK_ELBOW_YAW_{side}"], facts, cfg)
    if cfg.with_lidar:
        _add_lidar(bodies[cfg.mount.parent_body], cfg)

    _add_actuators(spec, facts)
    _add_sensors(spec, cfg)
    from .keyframes import add_stand_keyframe

    add_stand_keyframe(spec)
    return spec
