"""A fading upright torque on the floating base: a curriculum of assistance for standing tasks.

Why it exists (measured, ``docs/decisions.md``): at the gains the
PM-01's policies run (vendor walking gains, ankle kp 30 N·m/rad) the zero-action
stance is open-loop unstable. Gravity tips the robot about its ankles with a
stiffness m·g·h ≈ 42 kg · 9.81 m/s² · 0.75 m ≈ 310 N·m/rad, the two ankle PDs
resist with 2 · 30 = 60 N·m/rad, and under the paper's domain randomization
the robot falls in 0.6–1.1 s whatever the ankle gains (even kp 200 on ankles,
hips and knees: 44 falls in 32 envs × 5 s). A policy must learn active
balance before it can collect any task reward, which at the sample rates of a
CPU run leaves nothing for the task.

The remedy follows the virtual-assistant curriculum of Yu, Turk and Liu
("Learning Symmetric and Low-Energy Locomotion", SIGGRAPH 2018): an external
torque holds the base upright while the policy learns the task's motion, and
fades as the policy succeeds. Here the fade is tied to each env's curriculum
level (promoted on success, demoted on failure), so an env loses its help only
by succeeding with it:

    scale = clamp(1 - level / fade_level, 0, 1)
    tau   = scale · (stiffness · (z_base × ẑ) - damping · ω_⊥)              (world frame)
    F_xy  = scale · (-position_stiffness · (p_base - p_feet) - position_damping · (v_base - v_feet))

``z_base × ẑ`` has magnitude sin(tilt) and turns the base's z axis toward
vertical; ``ω_⊥`` is the base's angular velocity without its yaw part. A couple
alone is not enough: it keeps the pelvis upright while the legs tip about the
ankles and the hips flex (measured: 39 falls in 32 envs × 5 s with the couple
alone). The horizontal spring pulls the base over the midpoint of the feet
(p_feet, v_feet: the mean of the two foot bodies), so the robot can still walk,
crouch and jump (no vertical force, yaw free). From ``fade_level`` up the robot
is on its own; the sim-to-sim suite runs with the curriculum off (level 1), so
evaluation and deploy never see the assist.

Two fade rules (``BalanceAssistConfig.fade_rule``):

* ``level`` (default): the scale above, a function of the env's curriculum level,
  so the assist fades only as the *task* succeeds and harder terrain comes with it.
* ``falls``: each env keeps its own scale, which starts at the level's value and
  then moves at the end of every episode: up by ``falls_step_up`` after a failure
  (for the standing tasks, a fall), down by ``falls_step_down`` after any other end
  (success or time-out), clamped to [0, 1]. Standing is decoupled from the task:
  an env loses its help by not falling, whatever its terrain level. The scale
  settles where the failure rate p satisfies p · step_up = (1 − p) · step_down,
  i.e. p* = step_down / (step_up + step_down) (0.2 at the defaults) — unless the
  policy falls less than that even unassisted, in which case the scale reaches 0.

The force is an applied force, so ``SparsetravEnv.body_contact_force``
(contact = external − applied) is unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.core.env.proprio import quat_rotate

FADE_RULES = ("level", "falls")


@dataclass(frozen=True)
class BalanceAssistConfig:
    enabled: bool = False
    stiffness: float = 400.0
    """Upright stiffness at full assistance [N·m/rad]; above the ≈ 250 N·m/rad the ankle
    PDs leave unopposed (module docstring)."""
    damping: float = 60.0
    """On the base's roll/pitch rate [N·m·s/rad]: ζ ≈ 0.5 for the whole robot's ≈ 24 kg·m²
    about the ankles at the net stiffness."""
    position_stiffness: float = 1000.0
    """Horizontal spring from the base to the feet's midpoint [N/m]; above the m·g/h ≈ 515 N/m
    at which the robot tips about its ankles."""
    position_damping: float = 150.0
    """On the base's horizontal velocity relative to the feet's mean [N·s/m]."""
    fade_level: float = 0.5
    """Curriculum level at which the assist reaches zero (linear from full at level 0)."""
    fade_rule: str = "level"
    """``level`` or ``falls`` (module docstring)."""
    falls_step_up: float = 0.2
    """``falls`` rule: scale gained by an episode that ends in a failure."""
    falls_step_down: float = 0.05
    """``falls`` rule: scale lost by an episode that ends otherwise (success, time-out)."""
    promote_max_scale: float = 1.0
    """A success moves the env's curriculum only where its assist was at most this during
    the episode (1: every success; 0: only unassisted ones), so the level measures what
    the policy does on its own rather than what the assist makes up for."""

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "position_stiffness", "position_damping"):
            if getattr(self, name) < 0:
                raise ValueError(f"balance_assist.{name}={getattr(self, name)}: must be >= 0")
        if self.fade_rule not in FADE_RULES:
            raise ValueError(f"balance_assist.fade_rule={self.fade_rule!r}: choose one of "
                             f"{FADE_RULES}")
        if not (0.0 <= self.falls_step_up <= 1.0 and 0.0 <= self.falls_step_down <= 1.0):
            raise ValueError("balance_assist.falls_step_up/falls_step_down must be in [0, 1]")
        if not 0.0 <= self.promote_max_scale <= 1.0:
            raise ValueError(f"balance_assist.promote_max_scale={self.promote_max_scale}: "
                             "must be in [0, 1] (the largest assist a promoting success may have)")
        if self.promote_max_scale < 1.0 and self.fade_rule != "falls":
            raise ValueError(f"balance_assist.promote_max_scale={self.promote_max_scale} needs "
                             "fade_rule=falls: under the level rule the level sets the assist, "
                             "so an env below the fade level could never be promoted")
        if not 0.0 < self.fade_level <= 1.0:
            raise ValueError(f"balance_assist.fade_level={self.fade_level}: must be in (0, 1] "
                             "(the curriculum level where the assist ends)")


class BalanceAssist:
    """Computes and applies the fading upright couple; see the module docstring.

    Attributes: falls_scale (N,) float64 in [0, 1] or None — the ``falls`` rule's
    per-env scale, set from the levels the first time :meth:`scale` is asked.
    """

    def __init__(self, cfg: BalanceAssistConfig, base_body: int, foot_bodies: torch.Tensor
                 ) -> None:
        self.cfg, self.base, self.feet = cfg, base_body, foot_bodies
        self.falls_scale: torch.Tensor | None = None

    def level_scale(self, levels: torch.Tensor) -> torch.Tensor:
        """(N,) the ``level`` rule's assistance in [0, 1] for curriculum levels (N,)."""
        return (1.0 - levels / self.cfg.fade_level).clamp(0.0, 1.0)

    def scale(self, levels: torch.Tensor) -> torch.Tensor:
        """(N,) assistance in [0, 1] of each env (levels (N,): the curriculum's)."""
        if not self.cfg.enabled:
            return torch.zeros_like(levels)
        if self.cfg.fade_rule == "falls":
            if self.falls_scale is None:
                self.falls_scale = self.level_scale(levels).clone()
            return self.falls_scale
        return self.level_scale(levels)

    def credited(self, env_ids: torch.Tensor, success: torch.Tensor, levels: torch.Tensor
                 ) -> torch.Tensor:
        """(len,) bool: the successes of ``env_ids`` that count for the curriculum (those
        whose assist was at most ``promote_max_scale``; all of them at the default 1)."""
        if not self.cfg.enabled or self.cfg.promote_max_scale >= 1.0:
            return success
        return success & (self.scale(levels)[env_ids] <= self.cfg.promote_max_scale)

    def update(self, env_ids: torch.Tensor, failed: torch.Tensor, levels: torch.Tensor) -> None:
        """Episode ends of ``env_ids`` (failed (len,) bool): move the ``falls`` scales."""
        if not self.cfg.enabled or self.cfg.fade_rule != "falls" or len(env_ids) == 0:
            return
        current = self.scale(levels)
        delta = torch.where(failed, self.cfg.falls_step_up, -self.cfg.falls_step_down)
        current[env_ids] = (current[env_ids] + delta.to(current.dtype)).clamp(0.0, 1.0)

    def torque(self, base_quat: torch.Tensor, ang_vel_body: torch.Tensor,
               levels: torch.Tensor) -> torch.Tensor:
        """(N, 3) world-frame couple [N·m] from the base quaternion (N, 4), its body-frame
        angular velocity (N, 3) (a free joint's qvel[3:6]) and the levels (N,)."""
        n = base_quat.shape[0]
        up = torch.zeros(n, 3, dtype=base_quat.dtype, device=base_quat.device)
        up[:, 2] = 1.0
        z_base = quat_rotate(base_quat, up)
        omega = quat_rotate(base_quat, ang_vel_body)
        omega_perp = omega - (omega * up).sum(dim=1, keepdim=True) * up
        tau = self.cfg.stiffness * torch.cross(z_base, up, dim=1) - self.cfg.damping * omega_perp
        return self.scale(levels)[:, None].to(tau.dtype) * tau

    def force(self, base_pos: torch.Tensor, base_vel: torch.Tensor, feet_pos: torch.Tensor,
              feet_vel: torch.Tensor, levels: torch.Tensor) -> torch.Tensor:
        """(N, 3) world-frame force [N], horizontal only, from the base position and velocity
        (N, 3) and the foot bodies' positions and velocities (N, F, 3)."""
        c = self.cfg
        f = (-c.position_stiffness * (base_pos - feet_pos.mean(dim=1))
             - c.position_damping * (base_vel - feet_vel.mean(dim=1)))
        f[:, 2] = 0.0
        return self.scale(levels)[:, None].to(f.dtype) * f

    def apply(self, env) -> None:
        """Write the wrench into the base's ``xfrc_applied`` (held over the substeps)."""
        if not self.cfg.enabled:
            return
        b, levels = env.backend, env.curriculum.levels
        b.xfrc_applied[:, self.base, 3:] = self.torque(b.qpos[:, 3:7], b.qvel[:, 3:6], levels)
        b.xfrc_applied[:, self.base, :3] = self.force(
            b.xpos[:, self.base], b.qvel[:, :3], b.xpos[:, self.feet],
            env.body_lin_vel[:, self.feet], levels)
