"""Gait-shaping reward functions for legged tasks: feet air time, feet slip, base
orientation, base height, single stance and flight.

Each is a term function ``fn(env, **params) -> (N,)`` for a task config's ``rewards``
(:mod:`~sparsetrav.core.env.reward_terms`); none is in any task's block by default. The
usual legged-gym / mjlab forms, so weights from those projects carry over (both scale
every weight by the control step, as ``dt_scaled=True`` does here).

What they read of the :class:`~sparsetrav.core.env.term_env.TermEnv`: a foot is the
bodies ``env.ids.foot_bodies`` (F of them); it is *in contact* while its contact force
``env.body_contact_force`` exceeds ``threshold_n`` [N] (1 N, the base block's
threshold); foot speeds are ``env.body_lin_vel`` (the bodies' frame origins over the
last step, world) [m/s].

"Moving". Terms that only make sense while the task wants the robot to walk take a
``moving`` param: a function ``moving(env) -> (N,) bool`` the task puts in the term's
config (like ``func``, code, not a ``--set`` value), or None (always). A velocity task
passes ``‖command_xy‖ > 0.1``, a goal task "farther than the goal radius".

Per-env state. :func:`feet_air_time` needs each foot's time in the air across steps:
an :class:`AirTimeState` the task creates in ``setup`` as its attribute
``air_time_state`` (so the env snapshot, which walks the task, records it for exact
resume). Its tensor is allocated on the term's first call (None until then: a task
whose term is off keeps no state, and snapshots written without the field still
fit). It needs no reset hook: on the first step of an episode
(``episode_length_buf == 1``, the env steps before the terms run) the term clears that
env's row before counting.
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from sparsetrav.core.env.base_rewards import CONTACT_THRESHOLD_N
from sparsetrav.core.env.proprio import quat_rotate_inverse
from sparsetrav.core.env.term_env import TermEnv

MovingFn = Callable[[TermEnv], torch.Tensor]
#: the task attribute :func:`feet_air_time` keeps its :class:`AirTimeState` in
AIR_TIME_ATTR = "air_time_state"


def feet_in_contact(env: TermEnv, threshold_n: float = CONTACT_THRESHOLD_N) -> torch.Tensor:
    """(N, F) bool: each foot's contact force exceeds ``threshold_n`` [N]."""
    return env.body_contact_force[:, env.ids.foot_bodies] > threshold_n


def moving_mask(env: TermEnv, moving: MovingFn | None) -> torch.Tensor:
    """(N,) float64: 1 where ``moving(env)`` holds (everywhere when ``moving`` is None)."""
    if moving is None:
        return torch.ones(env.num_envs, dtype=torch.float64)
    if not callable(moving):
        raise ValueError(f"moving={moving!r}: a function moving(env) -> (N,) bool set in the "
                         "task's config (or None), not a --set value")
    return moving(env).to(torch.float64)


class AirTimeState:
    """Each env's and foot's time in the air so far, for :func:`feet_air_time`.

    ``air_time`` (N, F) float64 [s], or None before the term's first call. A task that
    lists the term keeps one as ``self.air_time_state`` (:data:`AIR_TIME_ATTR`).
    """

    def __init__(self) -> None:
        self.air_time: torch.Tensor | None = None

    def touchdowns(self, env: TermEnv, contact: torch.Tensor) -> torch.Tensor:
        """(N, F) [s]: the air time of each foot that lands this step (in contact now after
        at least one step without), 0 elsewhere; then counts this step (+dt in the air,
        0 in contact). Rows of envs on their episode's first step start from 0."""
        if self.air_time is None or self.air_time.shape != contact.shape:
            self.air_time = torch.zeros(contact.shape, dtype=torch.float64)
        fresh = env.episode_length_buf == 1
        self.air_time[fresh] = 0.0
        landed = self.air_time * contact
        self.air_time.copy_(torch.where(contact, torch.zeros_like(self.air_time),
                                        self.air_time + env.dt))
        return landed

    def reset(self, env_ids: torch.Tensor) -> None:
        """Clear the rows of ``env_ids`` (the term also clears them on its own)."""
        if self.air_time is not None:
            self.air_time[env_ids] = 0.0


def air_time_state(env: TermEnv) -> AirTimeState:
    """The :class:`AirTimeState` of the term's task (``env.task.air_time_state``)."""
    state = getattr(env.task, AIR_TIME_ATTR, None)
    if not isinstance(state, AirTimeState):
        raise ValueError(
            f"feet_air_time keeps each foot's air time on the task, but task "
            f"{getattr(env.task, 'name', type(env.task).__name__)!r} has no "
            f"{AIR_TIME_ATTR!r}: create one in its setup (self.{AIR_TIME_ATTR} = "
            "AirTimeState(), sparsetrav.core.env.gait_rewards)")
    return state


def feet_air_time(env: TermEnv, threshold: float = 0.5,
                  threshold_n: float = CONTACT_THRESHOLD_N,
                  moving: MovingFn | None = None) -> torch.Tensor:
    """Σ_f (t_air,f − ``threshold``) · 1[foot f lands now] · 1[moving] [s] (legged-gym's
    ``feet_air_time``).

    t_air,f [s] is the time foot f spent without contact before this step's touchdown
    (k steps in the air: k·dt); it is paid once, at touchdown, negative for steps shorter
    than ``threshold`` [s]. Nothing is paid while a foot is in the air, or where
    ``moving(env)`` is false (the air time still counts there). Keeps per-env state
    (:class:`AirTimeState` on the task; module docstring).
    """
    contact = feet_in_contact(env, threshold_n)
    landed = air_time_state(env).touchdowns(env, contact)
    paid = ((landed - threshold) * (landed > 0)).sum(dim=1)
    return paid * moving_mask(env, moving)


def feet_slip(env: TermEnv, threshold_n: float = CONTACT_THRESHOLD_N,
              moving: MovingFn | None = None) -> torch.Tensor:
    """Σ_f ‖v_f,xy‖² · 1[foot f in contact] [m²/s²]: horizontal foot speed squared while
    loaded (legged-gym / mjlab ``feet_slip``), · 1[moving] when ``moving`` is given."""
    speed_sq = env.body_lin_vel[:, env.ids.foot_bodies, :2].square().sum(dim=-1)
    return (speed_sq * feet_in_contact(env, threshold_n)).sum(dim=1) * moving_mask(env, moving)


def body_quat(env: TermEnv, body: str) -> torch.Tensor:
    """(N, 4) orientation (w, x, y, z) of ``body``: "base" (the floating base) or "torso"
    (``env.ids.torso``)."""
    if body == "base":
        return env.base_quat
    if body == "torso":
        return env.backend.xquat[:, env.ids.torso]
    raise ValueError(f"body={body!r}: 'base' or 'torso'")


def base_orientation(env: TermEnv, body: str = "base") -> torch.Tensor:
    """g_x² + g_y² = sin²(tilt) [1]: gravity's unit vector in the ``body`` frame, its
    horizontal part squared (legged-gym ``orientation``); tilt = angle between the body z
    axis and world up."""
    quat = body_quat(env, body)
    down = torch.zeros(quat.shape[0], 3, dtype=quat.dtype)
    down[:, 2] = -1.0
    gravity = quat_rotate_inverse(quat, down)
    return gravity[:, :2].square().sum(dim=1).to(torch.float64)


def base_height(env: TermEnv, target: float) -> torch.Tensor:
    """(z_base − ``target``)² [m²]: the floating base's world height against a target
    [m] (legged-gym ``base_height`` on flat ground)."""
    return (env.base_pos[:, 2] - target).square().to(torch.float64)


def single_stance(env: TermEnv, threshold_n: float = CONTACT_THRESHOLD_N,
                  moving: MovingFn | None = None) -> torch.Tensor:
    """1[exactly one foot in contact] · 1[moving] [1] (legged-gym Cassie's ``no_fly``)."""
    one = feet_in_contact(env, threshold_n).sum(dim=1) == 1
    return one.to(torch.float64) * moving_mask(env, moving)


def flight(env: TermEnv, threshold_n: float = CONTACT_THRESHOLD_N) -> torch.Tensor:
    """1[no foot in contact] [1]: both feet off the ground (a hop or a fall), as a
    penalty with a negative weight."""
    none = ~feet_in_contact(env, threshold_n).any(dim=1)
    return none.to(torch.float64)
