"""Resolve the POLICY argument of ``sparsetrav evaluate`` to a policy factory.

``zero`` / ``random`` are baselines (the floor: they run every part);
anything else is an exported policy folder or file (``metadata.json`` beside
``policy.onnx`` / ``policy.ts``), loaded once and checked against every env.
An exported policy runs the parts its ``metadata.task`` declares (``TaskSpec.suite_part``).
"""

from __future__ import annotations

import pathlib

from sparsetrav.core.evaluate.parts import registered_parts
from sparsetrav.core.plugins import Registry, get_registry
from sparsetrav.core.policy import RandomPolicy, ZeroPolicy, load_policy

BASELINES = ("zero", "random")


def task_parts(task: str | None, registry: Registry | None = None) -> tuple[str, ...] | None:
    """The suite parts the registered ``task`` declares, or None if it declares none."""
    parts = tuple(part.name for spec, part in registered_parts(registry or get_registry())
                  if spec.name == task)
    return parts or None


def resolve_policy(spec: str, format: str | None = None, seed: int = 0,
                   registry: Registry | None = None):
    """``(factory(env) -> policy, default parts or None, display name)``."""
    if spec == "zero":
        return (lambda env: ZeroPolicy(env.num_actions)), None, "zero"
    if spec == "random":
        return (lambda env: RandomPolicy(env.num_actions, seed=seed)), None, "random"
    path = pathlib.Path(spec)
    if not path.exists():
        raise FileNotFoundError(f"POLICY {spec!r}: neither a baseline ({', '.join(BASELINES)}) "
                                "nor an exported policy folder/file")
    policy = load_policy(path, format)
    parts = task_parts(policy.metadata.task, registry)
    name = f"{policy.metadata.policy or path.name} ({policy.format}, task "
    name += f"{policy.metadata.task or '?'})"
    return (lambda env: policy), parts, name
