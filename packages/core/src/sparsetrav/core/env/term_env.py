"""What a reward, termination, success or observation function reads: the env at one
control step, as a typed view.

The env builds a :class:`TermEnv` (:meth:`SparsetravEnv.term_env`) for the step's
terminations and success, then after them for every reward term, then for the
observation terms; a term reads nothing else of the env (``terminated`` and
``ended_in_success`` are this step's only in the rewards' and observations' views).
Shapes: N envs, B bodies of the model, J actuated joints, nv velocity coordinates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import torch

if TYPE_CHECKING:
    from sparsetrav.core.env.history import FrameHistory
    from sparsetrav.core.env.rewards import RewardManager
    from sparsetrav.core.env.task import Task


@dataclass(frozen=True)
class TermEnv:
    """The env as reward terms see it (module docstring).

    task: the task whose state the term reads (a multi-phase task's phase block for that
    block's terms: :meth:`term_env`). num_envs: N. dt: control step [s].
    base_pos (N, 3): base position, world [m]. base_quat (N, 4): base orientation
    (w, x, y, z). body_lin_vel (N, B, 3): body velocities over the last step, world
    [m/s]. body_contact_force (N, B): |contact force| on each body, disturbances
    removed [N]. episode_length_buf (N,) long: steps since each env's reset.
    max_episode_length: the time-out [steps]. terminated (N,) bool: the episode ends
    now by a failure or a success. ended_in_success (N,) bool: it ends now as a
    success. backend: the batched simulator (``qpos`` (N, nq), ``qvel`` (N, nv),
    ``xpos`` (N, B, 3), ``xquat`` (N, B, 4), ``site_xpos``, ``output(name)``).
    ids: body and joint index sets of the robot (``torso``, ``hand_bodies``,
    ``foot_bodies``, ``arm_joints``, ...). pipeline: the actuation pipeline (``joints``
    table, ``desired_torque`` / ``abs_torque`` (N, J) [N·m], ``thermal`` (N, J),
    ``voltage`` (N,) [V]). actuated: the actuated joints (``q``, ``qd`` (N, J)).
    filter_result: this step's target filter output (``penalty`` (N,)).
    history: the proprio frame history (``flat()`` (N, L·D), this step's frame pushed
    before the observation terms). sensors: attached sensors by name (``frame.data``).
    rewards: the reward manager (``at_stake()`` (N,), ``step_terms`` (N, T)).
    """

    task: Task
    num_envs: int
    dt: float
    base_pos: torch.Tensor
    base_quat: torch.Tensor
    body_lin_vel: torch.Tensor
    body_contact_force: torch.Tensor
    episode_length_buf: torch.Tensor
    max_episode_length: int
    terminated: torch.Tensor
    ended_in_success: torch.Tensor
    backend: Any
    ids: Any
    pipeline: Any
    actuated: Any
    filter_result: Any
    history: FrameHistory
    sensors: dict[str, Any]
    rewards: RewardManager

    @classmethod
    def of(cls, env: Any, task: Task | None = None) -> TermEnv:
        """The view of ``env`` now (its task unless ``task`` is given)."""
        values = {f.name: getattr(env, f.name) for f in dataclasses.fields(cls)}
        if task is not None:
            values["task"] = task
        return cls(**values)

    def term_env(self, task: Task | None = None) -> TermEnv:
        """This view with ``task`` as the task (itself if None)."""
        return self if task is None else dataclasses.replace(self, task=task)
