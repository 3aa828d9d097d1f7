"""Exact env snapshots: what restores, and which differences between versions are refused."""

from __future__ import annotations

import pytest
import torch

from sparsetrav.core.env.snapshot import restore_env, snapshot_env


class _Backend:
    def __init__(self):
        self.qpos = torch.zeros(2, 3)

    def state_dict(self):
        return {"qpos": self.qpos.clone()}

    def load_state_dict(self, state):
        self.qpos.copy_(state["qpos"])


class _Assist:  # a project object (walked because its module is a sparsetrav one)
    def __init__(self, optional=False):
        self.gain = torch.ones(2)
        if optional:
            self.falls_scale = None  # a per-env state a newer version adds, unset by default


class _Env:
    def __init__(self, optional=False):
        self.backend = _Backend()
        self.assist = _Assist(optional)
        self.steps = 0


for cls in (_Backend, _Assist, _Env):
    cls.__module__ = "sparsetrav.tests.snapshot"


def test_snapshot_restores_tensors_in_place_and_scalars():
    env = _Env()
    shared = env.assist.gain  # another object's view must see the restored values
    saved = snapshot_env(env)
    env.assist.gain += 5.0
    env.backend.qpos += 1.0
    env.steps = 7
    restore_env(env, saved)
    assert env.assist.gain is shared and torch.equal(shared, torch.ones(2))
    assert torch.equal(env.backend.qpos, torch.zeros(2, 3)) and env.steps == 0


def test_a_state_file_from_before_an_unset_optional_field_still_restores():
    old = snapshot_env(_Env(optional=False))
    new_env = _Env(optional=True)
    new_env.steps = 3
    restore_env(new_env, old)
    assert new_env.steps == 0 and new_env.assist.falls_scale is None
    # and the other way: a newer file with the field unset, into an older env
    restore_env(_Env(optional=False), snapshot_env(_Env(optional=True)))


def test_a_field_that_holds_state_on_one_side_only_is_refused():
    env = _Env(optional=True)
    env.assist.falls_scale = torch.full((2,), 0.4)
    with pytest.raises(ValueError, match=r"here but not saved \['assist.falls_scale'\]"):
        restore_env(env, snapshot_env(_Env(optional=False)))
    with pytest.raises(ValueError, match=r"saved but not here \['assist.falls_scale'\]"):
        restore_env(_Env(optional=False), snapshot_env(env))


class _Ids:  # derived constants of the build (an env's ``ids``)
    def __init__(self, name="arm_joints"):
        setattr(self, name, torch.arange(3))


_Ids.__module__ = "sparsetrav.tests.snapshot"


def test_ids_are_no_state_and_a_file_whose_ids_differ_restores():
    env = _Env()
    env.ids = _Ids()
    saved = snapshot_env(env)
    assert not any(k.startswith("ids") for k in saved["objects"])
    # A state file written while ids was walked, under a since renamed field.
    saved["objects"]["ids.limb_budgets.[0]"] = torch.ones(2)
    saved["objects"]["ids.arm_joints"] = torch.arange(5)
    env.ids = _Ids("limb_joints")
    env.steps = 4
    restore_env(env, saved)
    assert env.steps == 0 and torch.equal(env.ids.limb_joints, torch.arange(3))


def test_a_mirror_built_after_the_save_is_no_state():
    """Symmetry switched on at a resume builds the env's mirror (index maps) the state
    file was saved without."""
    saved = snapshot_env(_Env())
    env = _Env()
    env.mirror = _Ids("qpos_ids")
    env.steps = 2
    restore_env(env, saved)
    assert env.steps == 0 and torch.equal(env.mirror.qpos_ids, torch.arange(3))
