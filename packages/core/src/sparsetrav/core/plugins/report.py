"""What ``sparsetrav plugins`` shows: rows of the registry, where each kind is chosen,
its conflicts and its load errors."""

from __future__ import annotations

from dataclasses import dataclass

from sparsetrav.core.plugins.registry import Registry, duplicate_message

KIND_USES: dict[str, str] = {
    "robot": "a task config's robot (task.robot=NAME); sparsetrav demo/render --robot",
    "sensor": "a task config's lidar (task.lidar_sensor=NAME)",
    "actuator_model": "built-in stages (pd, dc_motor, ...): their params in the robot's "
                      "ActuationConfig; any other: env.actuator_models=[NAME] / --actuator-model "
                      "of train, distill, env rollout",
    "encoder": "distill's student encoder (encoder=NAME / distill --encoder NAME)",
    "task": "TASK of train and env rollout, distill --task, evaluate",
    "terrain": "the tasks' worlds; sparsetrav render --terrain, deploy run --terrain",
    "effect": "the sysid gap finder's library (sysid analyze / fit); env.model_extension",
    "hardware": "sparsetrav deploy run --transport NAME",
}
"""Where a registered name of each kind is chosen (config key / command-line option)."""


@dataclass(frozen=True)
class PluginRow:
    kind: str
    name: str
    distribution: str
    version: str
    summary: str
    status: str  # "ok" or "conflict"


def plugin_rows(registry: Registry) -> list[PluginRow]:
    conflicted = set(registry.conflicts)
    return [
        PluginRow(r.kind, r.name, r.provider.distribution, r.provider.version,
                  r.spec.summary, "conflict" if (r.kind, r.name) in conflicted else "ok")
        for r in registry.registrations()
    ]


def use_lines(kinds: list[str]) -> list[str]:
    """``"<kind>: <where it is chosen>"`` for each of ``kinds`` (in order, once each)."""
    return [f"{k}: {KIND_USES.get(k, 'not chosen by name anywhere')}" for k in dict.fromkeys(kinds)]


def problem_lines(registry: Registry) -> list[str]:
    """One line per load error and per conflict, for the report below the table."""
    lines = [str(e) for e in registry.errors]
    lines += [duplicate_message(k, n, regs) for (k, n), regs in registry.conflicts.items()]
    return lines


def format_table(rows: list[list[str]], headers: list[str], max_width: int = 60) -> str:
    """A plain-text table; cells longer than ``max_width`` are cut with an ellipsis."""
    def cut(s: str) -> str:
        return s if len(s) <= max_width else s[: max_width - 1] + "…"

    cells = [headers] + [[cut(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    out = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in cells]
    out.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(out)
