"""The env's base reward block is config data: ``--set env.rewards.<name>.weight`` and
``.params.<p>`` reach its terms, the retired flat keys (``rewards.thermal=W``,
``rewards.thermal_threshold=V``) set the same values, an unknown term fails in one line
listing the block, and the block builds the paper's table in its order."""

from __future__ import annotations

import pytest

from sparsetrav.core.config import ConfigError, apply_overrides
from sparsetrav.core.env.base_rewards import BASE_REWARD_ALIASES, limb_budget
from sparsetrav.core.env.reward_terms import build_terms
from sparsetrav.core.env.vec_env import EnvConfig

TABLE = {"undesired_contact": -2.0, "contact_sliding": -0.1, "filter_clipping": -0.1,
         "joint_pos_limit": -100.0, "joint_vel_limit": -1.0, "joint_torque_limit": -1e-3,
         "thermal": -0.1, "battery": -0.1, "limb_torque_budget": -1e-4}


def test_default_block_is_the_table_in_order():
    terms = build_terms(EnvConfig().rewards)
    assert [(t.name, t.weight, t.dt_scaled, t.forfeit_on_failure) for t in terms] == [
        (name, weight, True, False) for name, weight in TABLE.items()]
    params = {name: c.params for name, c in EnvConfig().rewards.items() if c.params}
    assert params == {"joint_vel_limit": {"fraction": 0.9}, "thermal": {"threshold": 0.8},
                      "battery": {"threshold_v": 40.0},
                      "limb_torque_budget": {"leg_nm": 250.0, "arm_nm": 120.0,
                                             "other_nm": 60.0}}


def test_set_reaches_weights_and_params():
    cfg = apply_overrides(EnvConfig(), ["rewards.thermal.weight=0",
                                        "rewards.battery.params.threshold_v=38",
                                        "rewards.undesired_contact=-3"])
    assert cfg.rewards["thermal"].weight == 0.0
    assert cfg.rewards["battery"].params == {"threshold_v": 38}
    assert cfg.rewards["undesired_contact"].weight == -3.0
    assert "thermal" not in [t.name for t in build_terms(cfg.rewards) if t.weight != 0.0]
    assert EnvConfig().rewards["thermal"].weight == -0.1  # the input is not mutated


@pytest.mark.parametrize("old,new", [
    ("rewards.thermal_threshold=0.7", ("thermal", "threshold", 0.7)),
    ("rewards.battery_threshold_v=39", ("battery", "threshold_v", 39)),
    ("rewards.velocity_limit_fraction=0.8", ("joint_vel_limit", "fraction", 0.8)),
    ("rewards.leg_budget_nm=200", ("limb_torque_budget", "leg_nm", 200)),
    ("rewards.arm_budget_nm=100", ("limb_torque_budget", "arm_nm", 100)),
    ("rewards.other_budget_nm=50", ("limb_torque_budget", "other_nm", 50)),
])
def test_retired_flat_keys_are_aliases(old, new):
    term, param, value = new
    assert apply_overrides(EnvConfig(), [old]).rewards[term].params[param] == value
    assert len(BASE_REWARD_ALIASES) == 6


def test_unknown_term_is_one_line_listing_the_block():
    with pytest.raises(ConfigError) as info:
        apply_overrides(EnvConfig(), ["rewards.thermall.weight=0"], prefix="env.")
    text = str(info.value)
    assert "\n" not in text and "env.rewards.thermall" in text
    assert all(name in text for name in TABLE) and "did you mean 'thermal'" in text


def test_limb_budget_by_limb_name():
    assert [limb_budget(n, 250.0, 120.0, 60.0) for n in ("left_leg", "right_arm", "waist")] \
        == [250.0, 120.0, 60.0]
