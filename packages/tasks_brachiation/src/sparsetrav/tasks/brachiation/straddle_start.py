"""Straddle starts: one hook seated on bar k, the other on bar k+1 (mid-swing).

Placement (per variant, bar k and leading side), analytic
    A damped Gauss-Newton inverse kinematics on the robot's MuJoCo model
    (its own forward kinematics and body Jacobians, ``mj_jac``,
    ``mj_jacSubtreeCom``) over the floating base, the waist yaw and the ten arm
    joints, from the variant's settled bar-0 hang moved under the two bars.
    Residuals: each hook's seat (the bar axis point of the reference hang, in
    the hook's frame, shifted for the bar's radius) on its bar's axis in x and
    z (bars run along world y); each hook's bar direction (world y in the
    reference hang, in the hook's frame) along world y; the centre of mass
    below the two seats' midpoint in x and y. The damping keeps the steps, and
    so the solution, near the start pose; the joints stay in their own range
    (the settled hang's shoulders lie past the target filter's soft band,
    pressed there by the load). Lifted 1 mm like the two-hook hang.
Accepted when
    every residual converged (seats within ``tolerance`` of their axes), the
    placement is free of penetration
    (:mod:`~sparsetrav.tasks.brachiation.placement_check`) and, after the
    settle of :func:`~sparsetrav.tasks.brachiation.hang_start.settle_rows`
    holding the solved joints, both hooks are loaded on their own bars and the
    feet are free. A bar pair beyond the arms' reach does not converge and is
    reported as not ok.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from sparsetrav.tasks.brachiation.geometry import closest_on_bars, points_in_body
from sparsetrav.tasks.brachiation.hang_start import (
    REFERENCE_BAR_RADIUS,
    HangReference,
    HangStarts,
    NominalPoseConfig,
    settle_rows,
)
from sparsetrav.tasks.brachiation.placement_check import (
    PLACEMENT_TOLERANCE_M,
    min_contact_distance,
)

IK_TOLERANCE_M = 2e-3  # largest seat / centre-of-mass error of an accepted placement [m]


@dataclass(frozen=True)
class StraddleStarts:
    """Settled straddles: qpos (K, B, 2, nq) from bar k (B slots) with the left (side 0) or
    the right (side 1) hook leading on bar k+1; placed (K, B, 2, nq) their placements before
    the settle; ok (K, B, 2); ik_error (K, B, 2) the largest residual of the placement [m]
    (inf where not tried)."""

    qpos: torch.Tensor
    placed: torch.Tensor
    ok: torch.Tensor
    ik_error: torch.Tensor


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class StraddleIK:
    """The inverse kinematics of the module docstring on a CPU copy of the model."""

    def __init__(self, model: mujoco.MjModel, hooks: list[int], base_body: int,
                 joint_dofs: np.ndarray, joint_qpos: np.ndarray, lo: np.ndarray,
                 hi: np.ndarray, iterations: int = 200, damping: float = 1e-4,
                 pull: float = 0.0) -> None:
        self.model, self.data = model, mujoco.MjData(model)
        self.hooks, self.base = hooks, base_body
        self.dofs = np.concatenate([np.arange(6), joint_dofs])
        self.joint_qpos, self.lo, self.hi = joint_qpos, lo, hi
        self.iterations, self.damping, self.pull = iterations, damping, pull

    def _terms(self, seat_local, bar_dir_local):
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        seats, jseats, dirs, jdirs = [], [], [], []
        for h, body in enumerate(self.hooks):
            rot = d.xmat[body].reshape(3, 3)
            p = d.xpos[body] + rot @ seat_local[h]
            jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
            mujoco.mj_jac(m, d, jp, jr, p, body)
            u = rot @ bar_dir_local[h]
            seats.append(p)
            jseats.append(jp)
            dirs.append(u)
            jdirs.append(-_skew(u) @ jr)
        jc = np.zeros((3, m.nv))
        mujoco.mj_jacSubtreeCom(m, d, jc, self.base)
        return seats, jseats, dirs, jdirs, d.subtree_com[self.base].copy(), jc

    def solve(self, qpos0: np.ndarray, seat_local: np.ndarray, bar_dir_local: np.ndarray,
              axes_xz: np.ndarray) -> tuple[np.ndarray, float]:
        """Solve from ``qpos0`` for hook h's seat on the bar axis through ``axes_xz[h]``
        (x, z). Returns the qpos and the largest seat / centre-of-mass residual [m]."""
        d = self.data
        d.qpos[:] = qpos0
        q_ref = qpos0[self.joint_qpos].copy()
        error = np.inf
        for _ in range(self.iterations):
            seats, jseats, dirs, jdirs, com, jc = self._terms(seat_local, bar_dir_local)
            mid, jmid = (seats[0] + seats[1]) / 2, (jseats[0] + jseats[1]) / 2
            r = np.concatenate([seats[0][[0, 2]] - axes_xz[0], seats[1][[0, 2]] - axes_xz[1],
                                dirs[0][[0, 2]], dirs[1][[0, 2]], (com - mid)[:2]])
            jac = np.concatenate([jseats[0][[0, 2]], jseats[1][[0, 2]], jdirs[0][[0, 2]],
                                  jdirs[1][[0, 2]], (jc - jmid)[:2]])[:, self.dofs]
            position = np.concatenate([r[:4], r[8:]])
            error = float(np.abs(position).max())
            if error < 1e-6 and np.abs(r[4:8]).max() < 1e-6:
                break
            # Joint pull: rows sqrt(pull) * (q - q_ref) over the joint dofs.
            n_j = len(self.joint_qpos)
            pull_rows = np.zeros((n_j, len(self.dofs)))
            pull_rows[:, 6:] = np.sqrt(self.pull) * np.eye(n_j)
            r_all = np.concatenate([r, np.sqrt(self.pull) * (d.qpos[self.joint_qpos] - q_ref)])
            j_all = np.concatenate([jac, pull_rows])
            step = np.linalg.solve(j_all.T @ j_all + self.damping * np.eye(len(self.dofs)),
                                   -j_all.T @ r_all)
            dq = np.zeros(self.model.nv)
            dq[self.dofs] = step
            mujoco.mj_integratePos(self.model, d.qpos, dq, 1.0)
            d.qpos[self.joint_qpos] = np.clip(d.qpos[self.joint_qpos], self.lo, self.hi)
        seats, _, _, _, com, _ = self._terms(seat_local, bar_dir_local)
        mid = (seats[0] + seats[1]) / 2
        error = float(max(np.abs(seats[0][[0, 2]] - axes_xz[0]).max(),
                          np.abs(seats[1][[0, 2]] - axes_xz[1]).max(),
                          np.abs((com - mid)[:2]).max()))
        return d.qpos.copy(), error


def settle_straddle_starts(env, ladder, hang: HangStarts, ref: HangReference,
                           nominal: torch.Tensor, cfg: NominalPoseConfig,
                           grasp_radius: float, cup_local: torch.Tensor,
                           cup_offset: float) -> StraddleStarts:
    """Solve, check and settle every (variant, bar k in 0 .. n-3, leading side) straddle
    (module docstring). Uses the env rows as scratch, like the hanging starts; warns
    naming the variants that admit none."""
    n, layout = env.num_envs, env.backend.layout
    k_count, b_count = ladder.radii.shape
    names = list(env.pipeline.joints.names)
    q_index = np.asarray(layout.qpos_index(names))
    moved = [names.index(j) for j in (*env.robot.arm_joints, "J12_WAIST_YAW") if j in names]
    model = env.backend.model_of_env(0)
    dof_of = {model.jnt_qposadr[j]: model.jnt_dofadr[j] for j in range(model.njnt)}
    joint_qpos = q_index[moved]
    # The joints' own range: the settled hang's shoulders already lie past the target
    # filter's soft band (pressed there by the load), so the IK may not clip to it.
    jnt = [next(j for j in range(model.njnt) if model.jnt_qposadr[j] == a) for a in joint_qpos]
    lo, hi = model.jnt_range[jnt, 0], model.jnt_range[jnt, 1]
    ik = StraddleIK(model, env.ids.hand_bodies.tolist(), int(env.ids.base),
                    np.array([dof_of[a] for a in joint_qpos]), joint_qpos, lo, hi)
    hooks = env.ids.hand_bodies.tolist()

    qpos = torch.zeros(k_count, b_count, 2, layout.nq, dtype=torch.float64)
    placed_all = qpos.clone()
    ok = torch.zeros(k_count, b_count, 2, dtype=torch.bool)
    err = torch.full((k_count, b_count, 2), torch.inf, dtype=torch.float64)
    data = mujoco.MjData(model)
    triples = []
    for v in range(k_count):
        q0 = hang.qpos[v].numpy()
        data.qpos[:] = q0
        mujoco.mj_kinematics(model, data)
        bar_dir = np.stack([data.xmat[b].reshape(3, 3).T @ np.array([0.0, 1.0, 0.0])
                            for b in hooks])
        for k in range(int(ladder.num_bars[v]) - 2):
            for side in (0, 1):
                lead, trail = (k + 1, k) if side == 0 else (k, k + 1)
                bars = [lead, trail]  # hook 0 (left) on ``lead``
                seat = ref.seat_local.numpy().copy()
                for h in range(2):
                    seat[h, 2] += float(ladder.radii[v, bars[h]]) - REFERENCE_BAR_RADIUS
                axes = ladder.centres[v, bars][:, [0, 2]].numpy()
                start = q0.copy()
                start[0] += axes[:, 0].mean() - float(ladder.centres[v, 0, 0])
                start[2] += axes[:, 1].mean() - float(ladder.centres[v, 0, 2])
                q, e = ik.solve(start, seat, bar_dir, axes)
                q[2] += 0.001
                qpos[v, k, side] = torch.from_numpy(q)
                placed_all[v, k, side] = qpos[v, k, side]
                err[v, k, side] = e
                if e < IK_TOLERANCE_M:
                    triples.append((v, k, side))
    rows = torch.arange(n)
    zero_vel = torch.zeros(n, layout.nv, dtype=torch.float64)
    for start in range(0, len(triples), n):
        chunk = torch.tensor(triples[start:start + n])
        pick = chunk[rows % len(chunk)]
        v, k, side = pick.unbind(1)
        ladder.assign(env, rows, v)
        placed = placed_all[v, k, side]
        env.actuated.reset(rows)
        env.backend.set_state(rows, placed, zero_vel)
        first = rows[:len(chunk)]
        clear = min_contact_distance(env, first) >= -PLACEMENT_TOLERANCE_M
        targets = nominal.expand(n, -1).clone()
        targets[:, moved] = placed[:, torch.as_tensor(joint_qpos)]
        settled, good = settle_rows(env, targets, cfg)
        # Each hook still on its own bar.
        points = points_in_body(env, env.ids.hand_bodies, cup_local)
        want = torch.stack([torch.where(side == 0, k + 1, k), torch.where(side == 0, k, k + 1)],
                           dim=1)
        axis = ladder.endpoints[v[:, None], want]  # (n, 2, 2, 3)
        on_bar = torch.ones(n, 2, dtype=torch.bool)
        for h in range(2):
            dist, _, _ = closest_on_bars(points[:, h:h + 1], axis[:, h:h + 1],
                                         torch.ones(n, 1, dtype=torch.bool))
            on_bar[:, h] = (dist[:, 0] - cup_offset) < grasp_radius
        c_v, c_k, c_s = chunk.unbind(1)
        qpos[c_v, c_k, c_s] = settled[first]
        ok[c_v, c_k, c_s] = (good & on_bar.all(dim=1))[first] & clear
    none = torch.nonzero(~ok.flatten(1).any(dim=1)).flatten()
    if len(none):
        warnings.warn(f"brachiate straddle starts: none on ladder variants {none.tolist()} "
                      f"(bar spacing {[round(float(x), 3) for x in ladder.spacing[none]]} m): "
                      "beyond the arms' reach or unsettled; their straddle draws hang from "
                      "bar 0", stacklevel=2)
    return StraddleStarts(qpos=qpos, placed=placed_all, ok=ok, ik_error=err)
