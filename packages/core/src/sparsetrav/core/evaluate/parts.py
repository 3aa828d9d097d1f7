"""One table of the sim-to-sim suite, declared by the task it evaluates (``TaskSpec.suite_part``).

A :class:`SuitePart` says which fixed configurations its table has (a grid from its
``settings`` dataclass, whose defaults are the paper's), how one env's first episode
is scored into a row, and how its rows are written (a Markdown section and plots).
The suite (:mod:`~sparsetrav.core.evaluate.suite`) runs every part in
``(order, name)`` order on the task that declares it, under the validation
profile; ``--set <part>.<settings field>=value`` changes a part's settings.
"""

from __future__ import annotations

import abc
import pathlib
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import torch

from sparsetrav.core.config import apply_overrides
from sparsetrav.core.plugins import Registry, TaskSpec
from sparsetrav.core.plugins.task_contract import tasks_declaring


@dataclass(frozen=True)
class Configuration:
    """One row of a part's table.

    ``head``: the row's leading fields (e.g. ``h``, ``s``, ``trials``);
    ``task_changes``: the task-config fields this configuration sets; ``label``: the
    file stem of its video; ``skipped``: the row to report instead of running it
    (a configuration the robot does not fit), or None.
    """

    head: dict[str, Any]
    task_changes: dict[str, Any] = field(default_factory=dict)
    label: str = "configuration"
    skipped: dict[str, Any] | None = None


class PartScorer(abc.ABC):
    """Scores one configuration's env, fed once per control step after ``post_physics``."""

    @abc.abstractmethod
    def update(self, env, active: torch.Tensor) -> None:
        """``active`` (N,) bool: the envs still in their first episode."""

    @abc.abstractmethod
    def row(self) -> dict[str, Any]:
        """The row's result fields (rates, counts, per-trial flags)."""


class SuitePart(abc.ABC):
    """A table of the sim-to-sim suite; subclasses set ``name``, ``order``, ``settings``."""

    name: ClassVar[str]
    """The ``--part`` choice and the key of the part's rows in the results."""
    order: ClassVar[int] = 0
    """Parts run (and their configurations are numbered) in ``(order, name)`` order."""
    settings: ClassVar[type]
    """Dataclass of the part's grid and options; its defaults are the paper's."""

    @abc.abstractmethod
    def configurations(self, settings: Any, base: Any, trials: int) -> list[Configuration]:
        """The table's configurations; ``base`` is the task's default config."""

    @abc.abstractmethod
    def scorer(self, env, settings: Any) -> PartScorer:
        """A fresh scorer for one configuration's env."""

    @abc.abstractmethod
    def progress(self, row: dict[str, Any]) -> str:
        """One line about a finished row, for the console."""

    @abc.abstractmethod
    def markdown(self, rows: list[dict[str, Any]]) -> str:
        """The part's section of ``sim2sim.md`` (heading, blank line, table)."""

    def plot(self, rows: list[dict[str, Any]], out: pathlib.Path) -> dict[str, pathlib.Path]:
        """Plots of the rows written under ``out``: ``{files key: path}`` (none by default)."""
        return {}

    @abc.abstractmethod
    def smoke_overrides(self, episode_s: float) -> tuple[str, ...]:
        """``<part>.<field>=value`` overrides for one short configuration (the smoke
        pipeline), episodes ``episode_s`` long."""


def registered_parts(registry: Registry) -> list[tuple[TaskSpec, SuitePart]]:
    """Every declared part with the task spec declaring it, in run order."""
    pairs = [(spec, spec.suite_part) for spec in tasks_declaring(registry, "suite_part")]
    return sorted(pairs, key=lambda p: (p[1].order, p[1].name))


def select_parts(registry: Registry, names: Iterable[str]
                 ) -> list[tuple[TaskSpec, SuitePart]]:
    """The named parts (all declared ones if none are named), in run order; ValueError
    naming the unknown ones and the choices."""
    pairs = registered_parts(registry)
    names = tuple(names)
    known = [part.name for _, part in pairs]
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"Sim2SimConfig.parts={names!r}: unknown {unknown}; the task plugins "
                         f"declare {known}")
    return [p for p in pairs if not names or p[1].name in names]


def split_part_overrides(overrides: Iterable[str], part_names: Iterable[str]
                         ) -> dict[str, list[str]]:
    """``{part: [field=value, ...]}`` of the ``<part>.<field>=value`` overrides."""
    names = set(part_names)
    out: dict[str, list[str]] = {}
    for item in overrides:
        head, _, rest = item.partition(".")
        if head not in names or not rest:
            raise ValueError(f"part override {item!r}: write <part>.<settings field>=value, "
                             f"<part> one of {sorted(names)}")
        out.setdefault(head, []).append(rest)
    return out


def part_settings(part: SuitePart, overrides: Iterable[str]) -> Any:
    """The part's settings: defaults with ``overrides`` (``field=value``) applied."""
    return apply_overrides(part.settings(), list(overrides), prefix=f"{part.name}.")
