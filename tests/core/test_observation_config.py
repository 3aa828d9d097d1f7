"""Observation groups are task-config data: --set reaches their terms, a task adds a term
or a group by declaring it (the README's "Add an observation term"), the mirror follows."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.env.mirror import unchanged
from sparsetrav.core.env.observations import (
    ObservationTermConfig,
    add_terms,
    default_observations,
)
from sparsetrav.core.env.term_env import TermEnv
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv
from sparsetrav.core.plugins import get_registry

FAST = ["task.lidar=false", "task.terrain_variants=4", "env.sim.nthread=1", "env.seed=0"]


def base_height(env: TermEnv) -> torch.Tensor:
    """(N, 1) base height [m] (the README's example term)."""
    return env.base_pos[:, 2:3]


def test_every_task_config_declares_the_default_groups():
    registry = get_registry()
    for name in registry.names("task"):
        groups = registry.get("task", name).default_config().observations
        assert list(groups) == list(default_observations()), name


def test_set_reaches_groups_terms_and_params():
    cfg = get_registry().get("task", "ducking").default_config()
    new = apply_overrides(cfg, ["observations.aux=false",
                                "observations.privileged.terms.thermal=false",
                                "observations.privileged.terms.contacts.params.threshold_n=5"])
    assert not new.observations["aux"].enabled
    assert not new.observations["privileged"].terms["thermal"].enabled
    assert new.observations["privileged"].terms["contacts"].params == {"threshold_n": 5}
    assert cfg.observations["privileged"].terms["thermal"].enabled  # no mutation
    with pytest.raises(ConfigError, match="proprio"):
        apply_overrides(cfg, ["observations.propio=false"])
    with pytest.raises(ConfigError, match="func"):
        apply_overrides(cfg, ["observations.phase.terms.phase.func=x"])


def test_dropping_terms_and_groups_changes_the_emitted_observations():
    base = make_env("ducking", 2, FAST)
    env = make_env("ducking", 2, [*FAST, "task.observations.phase=false",
                                  "task.observations.privileged.terms.thermal=false"])
    obs, ref = env.get_observations(), base.get_observations()
    assert "phase" not in obs and "phase" in ref
    joints = len(env.pipeline.joints.names)
    assert obs["privileged"].shape[1] == ref["privileged"].shape[1] - joints
    assert torch.equal(obs["privileged"], ref["privileged"][:, :-joints])
    assert [t for t, _ in env.observation_layout["privileged"]] == [
        "task", "contacts", "base_velocity", "battery"]


def test_a_task_adds_a_term_and_a_group_in_its_config():
    spec = get_registry().get("task", "ducking")
    cfg = apply_overrides(spec.default_config(), [f[len("task."):] for f in FAST[:2]])
    # The README's edit: the default groups with one term appended to privileged.
    groups = add_terms(default_observations(), "privileged",
                       base_height=ObservationTermConfig(base_height, mirror=unchanged))
    groups = add_terms(groups, "height", critic_only=True,
                       base=ObservationTermConfig(base_height, mirror=unchanged))
    env_cfg = apply_overrides(EnvConfig(), ["num_envs=2", "sim.nthread=1", "critic_state=true"])
    env = SparsetravEnv(spec.factory(dataclasses.replace(cfg, observations=groups)), env_cfg)
    obs = env.get_observations()
    assert list(obs.keys())[-1] == "height"
    z = env.base_pos[:, 2:3].float()
    assert torch.equal(obs["privileged"][:, -1:], z) and torch.equal(obs["height"], z)
    assert env.observation_layout["privileged"][-1] == ("base_height", 1)
    mirrored = env.mirror.group("privileged", obs["privileged"])
    assert torch.equal(mirrored[:, -1:], z)  # the term's own mirror
    with pytest.raises(ValueError, match="already has"):
        add_terms(groups, "height", base=ObservationTermConfig(base_height))
    # Without env.critic_state a critic-only group is not emitted.
    plain = SparsetravEnv(spec.factory(dataclasses.replace(cfg, observations=groups)),
                          apply_overrides(env_cfg, ["critic_state=false"]))
    assert "height" not in plain.get_observations()
