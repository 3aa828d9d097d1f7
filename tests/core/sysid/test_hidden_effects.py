"""Hide an effect in a synthetic log; the finder, blind, must name it (the core of issue 8)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.hidden import (
    SEARCHABLE,
    draw_effect,
    oracle_gain,
    parameters_off_truth,
)
from sparsetrav.core.sysid.library import load_library


def _check_found(analysis, truth: dict) -> None:
    library = load_library()
    names = [e["name"] for e in analysis.summary["effects"]]
    assert names and names[0] in truth, f"found {names}, hidden {sorted(truth)}"
    oracle = oracle_gain(analysis, truth)
    for eff in analysis.summary["effects"]:
        bad = parameters_off_truth(library[eff["name"]], eff["params"], eff["intervals"],
                                   truth[eff["name"]])
        assert not bad, bad
    for chan, g in oracle.items():
        got = 1 - (analysis.summary["channels"][chan]["extended_rmse"] ** 2
                   / analysis.summary["channels"][chan]["baseline_rmse"] ** 2)
        assert got >= 0.5 * g, f"{chan}: held-out gain {got:.3f} < half the oracle's {g:.3f}"


# The seeded default-run draws come from the actuator and battery effects (the same
# draws as before the dynamics channel); the dynamics effects have their own test.
TORQUE_SIDE = tuple(e for e in SEARCHABLE if load_library()[e].channel != "dynamics")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_hidden_effect_is_named(make_log, seed):
    rng = np.random.default_rng(1000 + seed)
    name = TORQUE_SIDE[int(rng.integers(len(TORQUE_SIDE)))] if seed else TORQUE_SIDE[seed]
    truth = {name: draw_effect(name, rng)}
    analysis = analyze_log(make_log(truth, seed))
    assert oracle_gain(analysis, truth)[load_library()[name].channel] > 0.2  # detectable draw
    _check_found(analysis, truth)
    assert [e["name"] for e in analysis.summary["effects"]] == [name]


@pytest.mark.parametrize("name", ["joint_friction", "motor_zero_offset"])
def test_hidden_dynamics_effect_is_named(make_log, name):
    """The dynamics channel's effects: invisible to the actuator channel (the drive's torque
    from the measured state is unchanged), named from the windows' trajectories."""
    rng = np.random.default_rng(2000 + len(name))
    truth = {name: draw_effect(name, rng)}
    analysis = analyze_log(make_log(truth, 40 + len(name)))
    assert oracle_gain(analysis, truth)["dynamics"] > 0.2  # detectable draw
    _check_found(analysis, truth)
    assert [e["name"] for e in analysis.summary["effects"]] == [name]
    assert analysis.summary["effects"][0]["heldout_gain"].keys() == {"dynamics"}


@pytest.mark.benchmark
@pytest.mark.parametrize("seed", range(3, 30))
def test_hidden_effect_sweep(make_log, seed):
    rng = np.random.default_rng(1000 + seed)
    name = SEARCHABLE[int(rng.integers(len(SEARCHABLE)))]
    truth = {name: draw_effect(name, rng)}
    analysis = analyze_log(make_log(truth, seed))
    _check_found(analysis, truth)


def test_effects_on_three_channels_found(make_log):
    """One effect per channel; the friction is fitted with the torque bias fixed in the
    dynamics replay (a bias alone bends the windows' trajectories too)."""
    truth = {"torque_bias": {"bias": 1.2}, "battery_sag": {"k_sag_scale": 1.6},
             "joint_friction": {"coulomb": 1.0, "viscous": 0.2}}
    analysis = analyze_log(make_log(truth, 7))
    assert sorted(e["name"] for e in analysis.summary["effects"]) == sorted(truth)
    _check_found(analysis, truth)


@pytest.mark.parametrize("seed", [11, 12])
def test_null_log_no_effect(make_log, seed):
    """Null logs (nuisances only) must give "no effect".

    The default run checks 2 seeds; the ``slow`` sweep below runs 40. Binomial
    bound: if the false-name rate were 5%, 40/40 clean runs happen with
    probability 0.95^40 = 0.13, and >= 39/40 with probability 0.40; so 40/40
    supports a rate below 5% at the 13% level and a rate of 10% is rejected
    (0.9^40 = 0.015).
    """
    analysis = analyze_log(make_log({}, seed))
    assert analysis.summary["effects"] == []
    # Every joint-state channel was searched, the dynamics channel included.
    assert set(analysis.summary["channels"]) >= {"actuator", "battery", "dynamics"}
    assert {c.name for c in analysis.result.candidates} >= {"joint_friction", "motor_zero_offset"}


@pytest.mark.benchmark
def test_null_sweep(make_log):
    clean = sum(analyze_log(make_log({}, 100 + s)).summary["effects"] == [] for s in range(40))
    assert clean >= 38  # >= 95%


def _deadband_hook(pipeline, model):
    """Backlash-like drive dead band (outside the library): |tau| < 3 N·m is not delivered."""
    def hook(q, qd, tau):
        out = torch.sign(tau) * torch.clamp(tau.abs() - 3.0, min=0.0)
        tau.copy_(out)
        return tau
    return hook


def test_out_of_library_effect_flagged_not_named(make_log):
    analysis = analyze_log(make_log({}, 21, truth_hook=_deadband_hook))
    actuator = [e for e in analysis.summary["effects"]
                if load_library()[e["name"]].channel == "actuator"]
    assert actuator == [], f"a wrong confident name: {actuator}"
    flagged = [u for u in analysis.summary["unexplained"] if u["channel"] == "actuator"]
    assert flagged and flagged[0]["where"]["joints"] and flagged[0]["where"]["windows_s"]
