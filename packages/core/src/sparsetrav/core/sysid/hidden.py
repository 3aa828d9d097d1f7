"""Hidden-effect draws, the oracle gain and the parameter tolerance: what the hidden-effect
tests and the confusion benchmark share.

``draw_effect(name, rng)`` gives a magnitude that is detectable on a 10 s
synthetic log (the tests also check the oracle gain of each draw); the oracle
gain is the gain of the true effect at its true values, with no fitting;
``parameters_off_truth`` applies issue 8's acceptance rule for fitted values.
"""

from __future__ import annotations

import numpy as np

from sparsetrav.core.sysid.library import load_library

SEARCHABLE = ("torque_scale", "torque_bias", "pd_gain_mismatch", "actuation_delay",
              "thermal_derating", "battery_sag", "joint_friction", "motor_zero_offset")
"""Effects on the joint-state channels this version replays (actuator, battery, dynamics)."""


def draw_effect(name: str, rng: np.random.Generator) -> dict[str, float]:
    """A detectable magnitude of effect ``name`` (sign and size at random)."""
    sign = float(rng.choice([-1.0, 1.0]))
    if name == "torque_scale":
        return {"scale": 1 + sign * rng.uniform(0.04, 0.15)}
    if name == "torque_bias":
        return {"bias": sign * rng.uniform(0.5, 2.0)}
    if name == "pd_gain_mismatch":
        return {"kp_scale": 1 + sign * rng.uniform(0.08, 0.2),
                "kd_scale": 1 - sign * rng.uniform(0.2, 0.5)}
    if name == "actuation_delay":
        return {"steps": int(rng.integers(1, 4))}
    if name == "thermal_derating":
        return {"derating": rng.uniform(0.1, 0.3)}
    if name == "battery_sag":
        return {"k_sag_scale": rng.uniform(1.3, 2.0) if sign > 0 else rng.uniform(0.4, 0.7)}
    if name == "joint_friction":  # on top of the PM-01's own 0.8 N·m and 0.6 N·m·s/rad
        return {"coulomb": rng.uniform(0.5, 2.0), "viscous": rng.uniform(0.1, 0.5)}
    if name == "motor_zero_offset":
        return {"offset": sign * rng.uniform(0.015, 0.05)}
    raise KeyError(f"no draw for effect {name!r}; drawable: {SEARCHABLE}")


def oracle_gain(analysis, effects: dict) -> dict[str, float]:
    """Gain per channel of the true ``effects`` (name -> params), without fitting.

    A channel that depends on others (dynamics on actuator) replays their true
    effects too, as the finder replays their fitted ones.
    """
    library = load_library()
    out = {}
    for name, st in analysis.result.states.items():
        chans = {name, *getattr(st.channel, "depends_on", ()),
                 *getattr(st.channel, "load_from", ())}
        mine = {e: v for e, v in effects.items() if library[e].channel in chans}
        if mine:
            r = st.channel.residuals([mine])[0]
            out[name] = 1.0 - float(np.sum(r ** 2)) / float(np.sum(st.baseline_residual ** 2))
    return out


def parameters_off_truth(effect, fitted: dict, intervals: dict, truth: dict) -> list[str]:
    """Parameters of ``effect`` whose fit misses the truth by more than max(3 interval
    widths, 15 % of the truth's departure from neutral), one line each (empty: all in)."""
    bad = []
    for p in effect.params:
        lo, hi = intervals[p.name]
        tol = max(3 * (hi - lo), 0.15 * abs(truth[p.name] - p.neutral))
        if abs(fitted[p.name] - truth[p.name]) > tol + 1e-9:
            bad.append(f"{p.name}: fit {fitted[p.name]:.4g} vs truth {truth[p.name]:.4g} "
                       f"(tol {tol:.3g})")
    return bad
