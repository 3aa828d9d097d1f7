"""Observation groups declared as data: a task config's ordered ``observations``.

A task config keeps its groups in a field ``observations`` (``dict[str,
ObservationGroupConfig]``, in the order the env's TensorDict holds them); a group is an
ordered ``terms`` mapping of name -> :class:`ObservationTermConfig`. A term names a
module-level function ``func(env, **params)`` returning (N, D) (``env`` a
:class:`~sparsetrav.core.env.term_env.TermEnv`, the task as ``env.task``), or None when
it has nothing to give in this env (no lidar attached, a task without auxiliary
targets): it is left out, and a group left with no term is not emitted. The group's
tensor is its terms' outputs as float32 joined along dim 1 (a one-term group is that
term's tensor as is, e.g. the (N, A, E, 4) lidar grid). A group marked ``critic_only`` is
emitted only with ``env.critic_state`` (the actor and the student never read it).

Mirrors. A term's ``mirror`` (``fn(env_mirror, x) -> x``, :mod:`~sparsetrav.core.env.mirror`)
maps its columns under the left/right mirror; None hands them to the task's
:meth:`~sparsetrav.core.env.task.Task.mirror_observation` with the group's name.

Config edits: ``--set task.observations.<group>.terms.<term>.params.<key>=V`` changes a
parameter, ``task.observations.<group>.terms.<term>=false`` drops a term and
``task.observations.<group>=false`` a group (``enabled``); an unknown name fails listing
the declared ones. ``func`` and ``mirror`` are code: set in the task's config. Adding a
term or a group is an entry in the task config's ``observations`` default
(:func:`default_observations` with the task's own added by :func:`add_terms`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch

from sparsetrav.core.env import mirror as mirrors
from sparsetrav.core.env.term_env import TermEnv

ObservationFn = Callable[..., torch.Tensor | None]


@dataclass(frozen=True)
class ObservationTermConfig:
    """One term: the columns ``func(env, **params)`` gives (module docstring)."""

    func: ObservationFn
    params: dict[str, Any] = field(default_factory=dict)
    mirror: Callable[..., torch.Tensor] | None = None  # None: the task's mirror
    enabled: bool = True  # False drops the term

    #: ``task.observations.<group>.terms.<term>=false`` sets this field
    scalar_field: ClassVar[str] = "enabled"

    def __post_init__(self) -> None:
        if not callable(self.func):
            raise ValueError(f"func={self.func!r}: an observation term's func is a function "
                             "fn(env, **params) set in the task's config, not by --set")

    def __hash__(self) -> int:
        return hash((self.func, self.mirror, self.enabled, tuple(sorted(self.params.items()))))


@dataclass(frozen=True)
class ObservationGroupConfig:
    """One group: its ordered terms, whether only the critic reads it, whether it is on."""

    terms: dict[str, ObservationTermConfig]
    critic_only: bool = False  # emitted only with env.critic_state
    enabled: bool = True  # False drops the group

    #: ``task.observations.<group>=false`` sets this field
    scalar_field: ClassVar[str] = "enabled"

    def __hash__(self) -> int:
        return hash((tuple(self.terms.items()), self.critic_only, self.enabled))


# -- the terms every task has ---------------------------------------------------------------
def proprio_history(env: TermEnv) -> torch.Tensor:
    """(N, L·(3A + 6)) the last ``history_length`` proprio frames, oldest first
    (:mod:`~sparsetrav.core.env.proprio`; the env pushes one frame per step)."""
    return env.history.flat()


def task_command(env: TermEnv) -> torch.Tensor:
    """(N, C) the task's command (:meth:`Task.command`)."""
    return env.task.command(env)


def task_privileged(env: TermEnv) -> torch.Tensor:
    """(N, P) the task's privileged state (:meth:`Task.privileged`)."""
    return env.task.privileged(env)


def body_contacts(env: TermEnv, threshold_n: float = 1.0) -> torch.Tensor:
    """(N, C) 1 where a hand or foot (``ids.contact_bodies``) feels more than
    ``threshold_n`` [N]."""
    return env.body_contact_force[:, env.ids.contact_bodies] > threshold_n


def base_velocity(env: TermEnv) -> torch.Tensor:
    """(N, 6) the free base's qvel: linear (world) [m/s], angular (body) [rad/s]."""
    return env.backend.qvel[:, :6]


def battery_level(env: TermEnv) -> torch.Tensor:
    """(N, 1) battery voltage over its nominal voltage."""
    p = env.pipeline
    return p.voltage[:, None].float() / p.config.battery.v_nom


def joint_thermal(env: TermEnv) -> torch.Tensor:
    """(N, J) the actuators' thermal state (``pipeline.thermal``)."""
    return env.pipeline.thermal


def phase_id(env: TermEnv) -> torch.Tensor:
    """(N, 1) the task's phase id (:meth:`Task.phase`)."""
    return env.task.phase(env)[:, None]


def task_aux_targets(env: TermEnv) -> torch.Tensor | None:
    """(N, X) targets of the student's auxiliary heads (:meth:`Task.aux_targets`) or None."""
    return env.task.aux_targets(env)


def time_left(env: TermEnv) -> torch.Tensor:
    """(N, 1) the fraction of the episode left before the time-out."""
    return (1.0 - env.episode_length_buf.double() / env.max_episode_length)[:, None]


def reward_at_stake(env: TermEnv) -> torch.Tensor:
    """(N, 1) what the ``forfeit_on_failure`` terms earned this episode (lost on a failure)."""
    return env.rewards.at_stake()[:, None].double()


def task_critic_state(env: TermEnv) -> torch.Tensor | None:
    """(N, C) the task's episode state for the critic (:meth:`Task.critic_state`) or None."""
    return env.task.critic_state(env)


def sensor_frame(env: TermEnv, name: str) -> torch.Tensor | None:
    """The frame of the attached sensor ``name`` (the lidar: (N, A, E, 4)), None without it."""
    sensor = env.sensors.get(name)
    return None if sensor is None else sensor.frame.data


def default_observations() -> dict[str, ObservationGroupConfig]:
    """The groups every task emits unless its config declares others: ``proprio`` (the
    student's history), ``command``, ``privileged`` (the task's part, then contacts, base
    velocity, battery, thermal), ``phase``, ``aux`` (ladder tasks), ``critic_state``
    (critic only: time left, reward at stake, the task's part) and ``lidar``."""
    t = ObservationTermConfig
    same = mirrors.unchanged
    return {
        "proprio": ObservationGroupConfig({"history": t(proprio_history,
                                                        mirror=mirrors.proprio_history)}),
        "command": ObservationGroupConfig({"command": t(task_command)}),
        "privileged": ObservationGroupConfig({
            "task": t(task_privileged),
            "contacts": t(body_contacts, {"threshold_n": 1.0}, mirror=mirrors.contact_bodies),
            "base_velocity": t(base_velocity, mirror=mirrors.base_velocity),
            "battery": t(battery_level, mirror=same),
            "thermal": t(joint_thermal, mirror=mirrors.joint_scalars),
        }),
        "phase": ObservationGroupConfig({"phase": t(phase_id, mirror=same)}),
        "aux": ObservationGroupConfig({"aux": t(task_aux_targets)}),
        "critic_state": ObservationGroupConfig({
            "time_left": t(time_left, mirror=same),
            "reward_at_stake": t(reward_at_stake, mirror=same),
            "task": t(task_critic_state),
        }, critic_only=True),
        "lidar": ObservationGroupConfig({"lidar": t(sensor_frame, {"name": "lidar"})}),
    }


def add_terms(groups: Mapping[str, ObservationGroupConfig], group: str,
              critic_only: bool = False, **terms: ObservationTermConfig
              ) -> dict[str, ObservationGroupConfig]:
    """A copy of ``groups`` with ``terms`` appended to ``group`` (a new group at the end,
    ``critic_only`` as given, when there is none of that name)."""
    out = dict(groups)
    old = out.get(group)
    if old is None:
        out[group] = ObservationGroupConfig(dict(terms), critic_only=critic_only)
    else:
        clash = sorted(set(old.terms) & set(terms))
        if clash:
            raise ValueError(f"observation group {group!r} already has terms {clash}")
        out[group] = dataclasses.replace(old, terms={**old.terms, **terms})
    return out


# -- evaluation ----------------------------------------------------------------------------
def evaluate_group(group: ObservationGroupConfig, env: TermEnv
                   ) -> tuple[torch.Tensor, list[tuple[str, int]]] | None:
    """The group's tensor and its layout ``[(term, width)]`` (widths along dim 1), or None
    when no term gives anything."""
    parts, layout = [], []
    for name, term in group.terms.items():
        if not term.enabled:
            continue
        value = term.func(env, **term.params)
        if value is None:
            continue
        if value.ndim < 2 or value.shape[0] != env.num_envs:
            raise ValueError(f"observation term {name!r} returned {tuple(value.shape)}; "
                             f"expected ({env.num_envs}, D)")
        parts.append(value.float())
        layout.append((name, value.shape[1]))
    if not parts:
        return None
    return (parts[0] if len(parts) == 1 else torch.cat(parts, dim=1)), layout


def evaluate_observations(groups: Mapping[str, ObservationGroupConfig], env: TermEnv,
                          critic_state: bool) -> tuple[dict[str, torch.Tensor],
                                                       dict[str, list[tuple[str, int]]]]:
    """``name -> (N, ...)`` of the enabled groups (critic-only ones with ``critic_state``)
    in their declared order, and each emitted group's layout (:func:`evaluate_group`)."""
    out, layouts = {}, {}
    for name, group in groups.items():
        if not group.enabled or (group.critic_only and not critic_state):
            continue
        result = evaluate_group(group, env)
        if result is not None:
            out[name], layouts[name] = result
    return out, layouts
