"""Kinematic target trajectories: minimum-jerk moves between random waypoints, with holds.

Each joint moves from waypoint to waypoint along the quintic minimum-jerk
profile (zero velocity and acceleration at both ends), segment durations
0.5-1.5 s, a hold of 0-0.4 s after some of them. The legs of one side move
together as a squat (hip pitch, knee, ankle pitch coupled); every 1.5-3 s both
legs and arms make a fast kick (down in 0.1 s, held 0.15 s, back in 0.2 s),
which loads the battery the way a jump does (summed torque of several hundred
N·m: the sag reaches the voltage floor's neighbourhood).
"""

from __future__ import annotations

import numpy as np

from . import vendor


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def _one_joint(rng: np.random.Generator, t: np.ndarray, centre: float, span: float) -> np.ndarray:
    out = np.empty_like(t)
    start, value = 0.0, centre
    while start < t[-1] + 1e-9:
        goal = centre + span * rng.uniform(-1.0, 1.0)
        dur = rng.uniform(0.5, 1.5)
        hold = rng.uniform(0.0, 0.4) if rng.random() < 0.4 else 0.0
        sel = (t >= start) & (t < start + dur)
        out[sel] = value + (goal - value) * _min_jerk((t[sel] - start) / dur)
        sel = (t >= start + dur) & (t < start + dur + hold)
        out[sel] = goal
        start, value = start + dur + hold, goal
    return out


def _kicks(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """(T,) 0..1 profile of the fast kicks."""
    out = np.zeros_like(t)
    start = rng.uniform(0.5, 1.5)
    while start < t[-1]:
        for a, dur, up in ((start, 0.1, True), (start + 0.25, 0.2, False)):
            sel = (t >= a) & (t < a + dur)
            s = _min_jerk((t[sel] - a) / dur)
            out[sel] = s if up else 1 - s
        out[(t >= start + 0.1) & (t < start + 0.25)] = 1.0
        start += rng.uniform(1.5, 3.0)
    return out


def targets(rng: np.random.Generator, t: np.ndarray, lower: np.ndarray, upper: np.ndarray,
            amplitude: float = 0.3, margin: float = 0.06, kick: float = 0.35) -> np.ndarray:
    """(T, J) targets about the vendor default pose, inside ``margin`` of each joint's range."""
    q0 = vendor.DEFAULT_Q
    lo = lower + margin * (upper - lower)
    hi = upper - margin * (upper - lower)
    span = np.minimum(amplitude, 0.5 * np.minimum(q0 - lo, hi - q0))
    out = np.stack([_one_joint(rng, t, q0[j], span[j]) for j in range(q0.size)], axis=1)
    for leg in (vendor.LIMBS["left_leg"], vendor.LIMBS["right_leg"]):
        hip, knee, ankle = leg[0], leg[3], leg[4]
        depth = 0.5 * (1 - np.cos(np.clip(_one_joint(rng, t, 0.0, 1.0), -1, 1) * np.pi))
        out[:, knee] = np.clip(q0[knee] + 0.5 * depth, lo[knee], hi[knee])
        out[:, hip] = np.clip(q0[hip] - 0.25 * depth + out[:, hip] - q0[hip], lo[hip], hi[hip])
        out[:, ankle] = np.clip(q0[ankle] - 0.2 * depth, lo[ankle], hi[ankle])
    k = kick * _kicks(rng, t)
    for leg in (vendor.LIMBS["left_leg"], vendor.LIMBS["right_leg"]):
        out[:, leg[0]] -= k
        out[:, leg[3]] += 1.6 * k
        out[:, leg[4]] -= 0.6 * k
    for arm in (vendor.LIMBS["left_arm"], vendor.LIMBS["right_arm"]):
        out[:, arm[0]] -= 1.5 * k
        out[:, arm[3]] -= 1.0 * k
    return np.clip(out, lo, hi)
