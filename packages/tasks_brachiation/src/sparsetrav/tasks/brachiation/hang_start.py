"""Hanging start states, computed once per ladder variant, and the ladder tasks' nominal pose.

Nominal pose
    The env maps actions to targets as ``default + scale * action``, with the
    robot's standing default. Arms overhead are ~2.9 rad from it (more than the
    action clip allows), so a policy at zero action would drop off the bar. All
    ladder tasks therefore set ``env.action_offset`` to it in setup: zero action
    means the *nominal hang pose* — the arm angles of the robot's own numerically
    settled ``hanging`` keyframe, the legs of its default pose plus
    :attr:`NominalPoseConfig.joint_offsets` (a tuck, so the feet clear the floor
    under the lowest 1.6 m bars), clipped into the target filter's soft band. The
    four tasks share it, so teacher and student actions mean the same thing.
Hanging start states
    1. Reference: the robot's ``hanging`` scene (bar along y at 2 m, radius
       2 cm, both hooks seated, settled by the hardware package). Its keyframe
       gives, for each hook, where the bar axis sits in the hook body's frame
       (the *seat*); a bar of radius r sits r - 2 cm further along the hook's
       local z (the crossbar rests on top of the bar).
    2. Placement, per variant: the nominal pose, translated so the two seats'
       midpoint lies on the chosen bar's axis, turned about the bar axis until
       the centre of mass hangs straight below it, lifted 1 mm.
    3. Settle, in the env's own backend and actuation pipeline, holding the
       nominal targets for ``settle_s`` with viscous drag on the base (so the
       pendulum swing dies out), all variants in parallel over the env rows.
    The settled qpos (velocities zeroed) is cached per variant; resets copy it.
    A variant whose hooks are not both loaded, or whose feet touch the floor,
    after the settle is reported (``ok`` False) so a task can refuse it.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.env.proprio import quat_rotate_inverse
from sparsetrav.tasks.brachiation.geometry import (
    CONTACT_THRESHOLD_N,
    ContactSensors,
    points_in_body,
    quat_mul,
)

REFERENCE_BAR_RADIUS = 0.02  # [m], the robot's hanging scene
REFERENCE_BAR_HEIGHT = 2.0  # [m]


@dataclass(frozen=True)
class NominalPoseConfig:
    """Offsets of the nominal hang pose from the robot default, beyond the arms [rad]."""

    joint_offsets: tuple[tuple[str, float], ...] = (
        ("J00_HIP_PITCH_L", -1.2), ("J06_HIP_PITCH_R", -1.2),
        ("J03_KNEE_PITCH_L", 1.8), ("J09_KNEE_PITCH_R", 1.8),
    )
    settle_s: float = 1.0
    """Settle time of the hanging start states [s]."""
    drag_per_s: float = 4.0
    """Base drag during the settle, as force / (mass * speed) [1/s]."""

    def __post_init__(self) -> None:
        if self.settle_s <= 0:
            raise ValueError(f"NominalPoseConfig.settle_s={self.settle_s}: must be > 0 [s]")
        if self.drag_per_s < 0:
            raise ValueError(f"NominalPoseConfig.drag_per_s={self.drag_per_s}: must be >= 0")


@dataclass(frozen=True)
class HangReference:
    """What the robot's own hanging scene tells about hanging (see module docstring)."""

    arm_q: dict[str, float]
    """Arm joint angles of the settled reference hang [rad]."""
    seat_local: torch.Tensor
    """(2, 3) bar axis point in the left/right hook body frame, for a 2 cm bar [m]."""
    torso_drop: float
    """Height of the bar axis above the torso body while hanging [m]."""


def hang_reference(env) -> HangReference:
    """Read the robot's ``hanging`` keyframe and locate the bar in each hook's frame."""
    robot = env.robot
    if "hanging" not in robot.scene_keyframes:
        raise ValueError(f"robot {robot.name!r} has no 'hanging' scene; the ladder tasks take "
                         "their hang pose from it")
    spec = robot.build_scene("hanging", bar_radius_m=REFERENCE_BAR_RADIUS,
                             bar_height_m=REFERENCE_BAR_HEIGHT)
    key_name = robot.scene_keyframes["hanging"]
    qpos = torch.tensor(next(list(k.qpos) for k in spec.keys if k.name == key_name),
                        dtype=torch.float64)
    if qpos.shape[0] != env.backend.layout.nq:
        raise ValueError("the robot's hanging scene has a different qpos layout than the task "
                         "scene; the ladder must add static geoms only")
    # Kinematics of the reference pose in env row 0 (setup runs before any reset).
    env.backend.set_state([0], qpos[None], torch.zeros(1, env.backend.layout.nv))
    hooks = env.ids.hand_bodies
    pos, quat = env.backend.xpos[0, hooks], env.backend.xquat[0, hooks]
    bar_point = torch.stack([torch.zeros(2), pos[:, 1], torch.full((2,), REFERENCE_BAR_HEIGHT)],
                            dim=1).double()
    seat_local = quat_rotate_inverse(quat, bar_point - pos)
    names = env.pipeline.joints.names
    q_index = env.backend.layout.qpos_index(names)
    arm_q = {j: float(qpos[q_index[names.index(j)]]) for j in robot.arm_joints}
    torso_drop = REFERENCE_BAR_HEIGHT - float(env.backend.xpos[0, env.ids.torso, 2])
    return HangReference(arm_q=arm_q, seat_local=seat_local, torso_drop=torso_drop)


def nominal_pose(env, ref: HangReference, cfg: NominalPoseConfig) -> torch.Tensor:
    """(J,) nominal hang targets [rad] in the pipeline's joint order."""
    names = list(env.pipeline.joints.names)
    q = env.pipeline.joints.default_pos.clone()
    for joint, angle in ref.arm_q.items():
        q[names.index(joint)] = angle
    for joint, offset in cfg.joint_offsets:
        if joint not in names:
            raise ValueError(f"NominalPoseConfig.joint_offsets: unknown joint {joint!r}; "
                             f"joints are {names}")
        q[names.index(joint)] += offset
    band = env.pipeline.target_filter
    return torch.maximum(torch.minimum(q, band.soft_upper), band.soft_lower)


def _turn_about_y(angle: torch.Tensor) -> torch.Tensor:
    """(n, 4) quaternions of rotations by ``angle`` (n,) about world y."""
    zero = torch.zeros_like(angle)
    return torch.stack([torch.cos(angle / 2), zero, torch.sin(angle / 2), zero], dim=1)


@dataclass(frozen=True)
class HangStarts:
    """Cached per-variant hanging starts: qpos (K, nq); bar index (K,); ok (K,) bool."""

    qpos: torch.Tensor
    bar: torch.Tensor
    ok: torch.Tensor


def place_hang(env, ladder, rows: torch.Tensor, variants: torch.Tensor, bar: torch.Tensor,
               ref: HangReference, joints: torch.Tensor) -> torch.Tensor:
    """(n, nq) placement (module docstring, step 2) of env rows ``rows`` (their ladder
    variants ``variants`` (n,) already assigned) hanging from bar ``bar`` (n,): the joint
    pose ``joints`` ((J,) or (n, J); the bar-0 starts use the nominal pose) with the two
    seats' midpoint on the bar's axis, the centre of mass below it, lifted 1 mm. Leaves
    the rows in that state, actuation reset."""
    n, layout = len(rows), env.backend.layout
    q_index = torch.as_tensor(layout.qpos_index(env.pipeline.joints.names))
    base, hooks = env.ids.base, env.ids.hand_bodies
    qpos = torch.zeros(n, layout.nq, dtype=torch.float64)
    qpos[:, 3] = 1.0
    qpos[:, q_index] = joints
    zero_vel = torch.zeros(n, layout.nv, dtype=torch.float64)
    env.backend.set_state(rows, qpos, zero_vel)
    # Seats on the bar axis ...
    radius = ladder.radii[variants, bar]
    seat = ref.seat_local[None].repeat(n, 1, 1)
    seat[..., 2] += (radius - REFERENCE_BAR_RADIUS)[:, None]
    seats = points_in_body(env, hooks, seat)[rows].mean(dim=1)
    pivot = ladder.centres[variants, bar]
    qpos[:, :3] += pivot - seats
    env.backend.set_state(rows, qpos, zero_vel)
    # ... then turned about the bar axis until the centre of mass is below it.
    com = env.backend.output("subtree_com")[rows, base]
    angle = torch.atan2(com[:, 0] - pivot[:, 0], pivot[:, 2] - com[:, 2])
    c, s = torch.cos(angle), torch.sin(angle)
    rel = qpos[:, :3] - pivot
    qpos[:, 0] = pivot[:, 0] + c * rel[:, 0] + s * rel[:, 2]
    qpos[:, 2] = pivot[:, 2] - s * rel[:, 0] + c * rel[:, 2] + 0.001
    qpos[:, 3:7] = quat_mul(_turn_about_y(angle), qpos[:, 3:7])
    env.actuated.reset(rows)
    env.backend.set_state(rows, qpos, zero_vel)
    return qpos


def settle_rows(env, targets: torch.Tensor, cfg: NominalPoseConfig) -> tuple[torch.Tensor,
                                                                            torch.Tensor]:
    """Settle every env row from its current state (module docstring, step 3), holding the
    joint targets ``targets`` (N, J) with drag on the base. Returns the settled qpos (N, nq)
    (the rows are left there, velocities zeroed) and (N,) whether both hooks are loaded and
    the feet free."""
    rows = torch.arange(env.num_envs)
    base = env.ids.base
    mass = float(env.model.body_subtreemass[base])
    sensors = ContactSensors(env)
    for _ in range(max(1, round(cfg.settle_s / env.dt))):
        vel = env.backend.qvel[:, :6]
        env.backend.xfrc_applied[:, base, :3] = -cfg.drag_per_s * mass * vel[:, :3]
        env.backend.xfrc_applied[:, base, 3:] = -cfg.drag_per_s * mass * 0.1 * vel[:, 3:]
        env.actuated.control_step(targets)
    env.backend.xfrc_applied[:] = 0.0
    settled = env.backend.qpos.clone()
    env.backend.set_state(rows, settled,
                          torch.zeros(env.num_envs, env.backend.layout.nv, dtype=torch.float64))
    hands_loaded = (sensors.hands(env)[..., 2] < -CONTACT_THRESHOLD_N).all(dim=1)
    feet_free = (torch.linalg.norm(sensors.feet(env), dim=-1) < CONTACT_THRESHOLD_N).all(1)
    return settled, hands_loaded & feet_free


def settle_hang_starts(env, ladder, bar: torch.Tensor, ref: HangReference,
                       nominal: torch.Tensor, cfg: NominalPoseConfig) -> HangStarts:
    """Hanging start state of each ladder variant from bar ``bar[k]`` (K,) (module docstring).

    Runs before the first reset: it uses the env rows as scratch and leaves
    them in whatever state the last chunk settled to.
    """
    n, k_count = env.num_envs, ladder.num_variants
    rows = torch.arange(n)
    out = torch.zeros(k_count, env.backend.layout.nq, dtype=torch.float64)
    ok = torch.zeros(k_count, dtype=torch.bool)
    for start in range(0, k_count, n):
        chunk = torch.arange(start, min(k_count, start + n))
        variants = chunk[rows % len(chunk)]  # spare rows repeat variants of the chunk
        ladder.assign(env, rows, variants)
        place_hang(env, ladder, rows, variants, bar[variants], ref, nominal)
        settled, good = settle_rows(env, nominal.expand(n, -1).clone(), cfg)
        first = rows[:len(chunk)]
        out[chunk] = settled[first]
        ok[chunk] = good[first]
    return HangStarts(qpos=out, bar=bar.clone(), ok=ok)
