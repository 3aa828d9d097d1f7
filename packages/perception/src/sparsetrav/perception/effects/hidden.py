"""Hidden lidar effects for the tests and the confusion matrix: detectable draws.

``draw_lidar_effect(name, rng)`` gives a magnitude a 10 s synthetic log with
10 Hz frames shows clearly (the tests also check the oracle gain of each draw).
"""

from __future__ import annotations

import numpy as np

LIDAR_SEARCHABLE = ("lidar_range_bias", "lidar_range_noise", "lidar_edge_dropout",
                    "lidar_frame_freeze", "lidar_mount_miscalibration", "lidar_spurious_returns",
                    "lidar_edge_bleed", "lidar_beam_divergence", "lidar_mount_offset",
                    "lidar_latency")


def draw_lidar_effect(name: str, rng: np.random.Generator) -> dict[str, float]:
    """A detectable magnitude of lidar effect ``name`` (sign and size at random)."""
    sign = float(rng.choice([-1.0, 1.0]))
    if name == "lidar_range_bias":
        return {"bias": sign * rng.uniform(0.01, 0.04)}
    if name == "lidar_range_noise":
        return {"sigma": rng.uniform(0.015, 0.035)}
    if name == "lidar_edge_dropout":
        return {"drop_prob": rng.uniform(0.2, 0.5)}
    if name == "lidar_frame_freeze":
        return {"freeze_prob": rng.uniform(0.2, 0.4)}
    if name == "lidar_latency":
        return {"delay_s": rng.uniform(0.08, 0.2)}
    if name == "lidar_mount_miscalibration":
        return {"roll": sign * rng.uniform(0.01, 0.03), "pitch": rng.uniform(-0.03, 0.03),
                "yaw": -sign * rng.uniform(0.01, 0.03)}
    if name == "lidar_spurious_returns":
        return {"rate": rng.uniform(0.02, 0.05)}
    if name == "lidar_edge_bleed":
        return {"mix_prob": rng.uniform(0.25, 0.5)}
    if name == "lidar_mount_offset":
        return {"x": rng.uniform(-0.02, 0.02), "y": sign * rng.uniform(0.01, 0.025),
                "z": rng.uniform(-0.02, 0.02)}
    if name == "lidar_beam_divergence":
        return {"cone_scale": rng.uniform(1.5, 2.5)}
    raise KeyError(f"no draw for effect {name!r}; drawable: {LIDAR_SEARCHABLE}")
