"""The lidar effects of the sysid library (registered by sparsetrav-perception).

Each effect writes into the simulator's own lidar model, the training noise
model's :class:`TrainingNoiseConfig` inside a :class:`LidarConfig`, so a fitted
effect is used as is by ``train`` / ``evaluate`` / ``render``. Additive
parameters are departures from the config in force (the baseline keeps its own
range noise, edge and freeze rates); at neutral values the config is returned
unchanged (bit-identical frames, tested).
"""

from __future__ import annotations

import dataclasses
import math

from sparsetrav.core.sysid.effect import Effect, EffectParam
from sparsetrav.perception.lidar.raycast import LidarConfig

CHANNEL = "lidar"


def _channel(log, library, scene_xml=None):
    from sparsetrav.perception.effects.build import lidar_channel

    return lidar_channel(log, library, scene_xml)


def _noise(cfg: LidarConfig, **changes) -> LidarConfig:
    if not isinstance(cfg, LidarConfig):
        raise TypeError(f"lidar effects apply to a LidarConfig, got {type(cfg).__name__}")
    return dataclasses.replace(cfg, noise=dataclasses.replace(cfg.noise, **changes))



def _bias(cfg, v):
    if v["bias"] == 0.0:
        return cfg
    return _noise(cfg, range_bias=cfg.noise.range_bias + float(v["bias"]))


def _sigma(cfg, v):
    # Added in quadrature: an independent noise source on top of the modelled one.
    if v["sigma"] == 0.0:
        return cfg
    return _noise(cfg, range_sigma=math.hypot(cfg.noise.range_sigma, float(v["sigma"])))


def _divergence(cfg, v):
    if v["cone_scale"] == 1.0:
        return cfg
    return _noise(cfg, cone_angle=cfg.noise.cone_angle * float(v["cone_scale"]))


def _bleed(cfg, v):
    if v["mix_prob"] == 0.0:
        return cfg
    n = cfg.noise
    return _noise(cfg, edge_mix_prob=min(n.edge_mix_prob + float(v["mix_prob"]),
                                         1.0 - n.edge_drop_prob))


def _dropout(cfg, v):
    if v["drop_prob"] == 0.0:
        return cfg
    n = cfg.noise
    drop = min(n.edge_drop_prob + float(v["drop_prob"]), 1.0)
    # Dropping and mixing exclude each other: the mixed share yields where they would overlap.
    return _noise(cfg, edge_drop_prob=drop, edge_mix_prob=min(n.edge_mix_prob, 1.0 - drop))


def _spurious(cfg, v):
    """More corrupted returns (range ~ U(gate)) at an unchanged dropped-outlier rate."""
    rate = float(v["rate"])
    if rate == 0.0:
        return cfg
    n = cfg.noise
    corrupt = n.outlier_prob * n.outlier_corrupt_fraction + rate
    total = min(n.outlier_prob + rate, 1.0)
    return _noise(cfg, outlier_prob=total, outlier_corrupt_fraction=min(corrupt / total, 1.0))


def _freeze(cfg, v):
    if v["freeze_prob"] == 0.0:
        return cfg
    return _noise(cfg, freeze_prob=min(cfg.noise.freeze_prob + float(v["freeze_prob"]), 1.0))


def _latency(cfg, v):
    """The config as it is: the simulator's lidar casts at the current pose and has no
    frame latency to write; the replay reads ``delay_s`` (``extra["frame_delay"]``)."""
    if not isinstance(cfg, LidarConfig):
        raise TypeError(f"lidar effects apply to a LidarConfig, got {type(cfg).__name__}")
    return cfg


def _mount(cfg, v):
    rpy = (float(v["roll"]), float(v["pitch"]), float(v["yaw"]))
    if rpy == (0.0, 0.0, 0.0):
        return cfg
    old = cfg.noise.calib_fixed_rpy
    return _noise(cfg, calib_fixed_rpy=tuple(a + b for a, b in zip(old, rpy, strict=True)))


def _offset(cfg, v):
    xyz = (float(v["x"]), float(v["y"]), float(v["z"]))
    if xyz == (0.0, 0.0, 0.0):
        return cfg
    old = cfg.noise.calib_fixed_xyz
    return _noise(cfg, calib_fixed_xyz=tuple(a + b for a, b in zip(old, xyz, strict=True)))


def _synthesize(out, effects, seed: int = 0, cfg=None):
    from sparsetrav.perception.effects.synth import synthesize_with_lidar

    return synthesize_with_lidar(out, effects, seed=seed, cfg=cfg)


def _draw(name: str, rng):
    from sparsetrav.perception.effects.hidden import draw_lidar_effect

    return draw_lidar_effect(name, rng)


# Core reaches the lidar side through these (it never imports perception): the finder
# builds the replay with "channel"; the confusion benchmark synthesizes a log with
# lidar frames ("synthesize": (out, effects, seed, cfg) -> path) and draws a hidden
# magnitude ("draw": (name, rng) -> params).
_EXTRA = {"channel": _channel, "synthesize": _synthesize, "draw": _draw}
# A frame latency is replayed (frames cast at the poses delay_s before their stamps) and
# synthesized, but the simulator's lidar cannot carry it: fitted.yaml lists it under
# replay_only, as the sub-step actuation delay.
_DELAY_EXTRA = {**_EXTRA, "frame_delay": "delay_s", "replay_only": True}


def _prob(name: str, high: float, fd: float = 0.02) -> EffectParam:
    return EffectParam(name, 0.0, 0.0, high, resolution=0.01, fd_step=fd)


def _angle(name: str) -> EffectParam:
    return EffectParam(name, 0.0, -0.1, 0.1, "rad", resolution=0.003, fd_step=0.004)


LIDAR_EFFECTS: tuple[Effect, ...] = (
    Effect("lidar_range_bias", CHANNEL, "every range reads long or short by a constant",
           (EffectParam("bias", 0.0, -0.1, 0.1, "m", resolution=0.003),), apply_lidar=_bias,
           extra=_EXTRA),
    # Added in quadrature, the spread is flat in sigma at neutral (d hypot / d sigma = 0): a
    # 5e-5 m step saw nothing and the first step hit the bound. A 1 cm step gives a secant.
    Effect("lidar_range_noise", CHANNEL, "more range noise than modelled (added in quadrature)",
           (EffectParam("sigma", 0.0, 0.0, 0.05, "m", resolution=0.004, fd_step=0.01),),
           apply_lidar=_sigma, extra=_EXTRA),
    # Mixing alone: the beam cone is lidar_beam_divergence's (with a cone of its own, a
    # wider cone's fused edges were fitted as mixing, docs/decisions.md).
    Effect("lidar_edge_bleed", CHANNEL, "mixed pixels at depth edges (more mixing)",
           (_prob("mix_prob", 0.6),), apply_lidar=_bleed, extra=_EXTRA),
    # The beam cone (the sensor's optics), wider or narrower than the declared one: the
    # replay casts the footprint at the candidate's cone (a grid of 0.1, .casts).
    Effect("lidar_beam_divergence", CHANNEL, "the beam cone is wider or narrower than modelled",
           (EffectParam("cone_scale", 1.0, 0.5, 4.0, resolution=0.1, fd_step=0.05),),
           apply_lidar=_divergence, extra=_EXTRA),
    Effect("lidar_edge_dropout", CHANNEL, "edge pixels dropped to no return more often",
           (_prob("drop_prob", 0.7),), apply_lidar=_dropout, extra=_EXTRA),
    Effect("lidar_spurious_returns", CHANNEL, "plausible but wrong returns (range ~ U(gate))",
           (_prob("rate", 0.1, fd=0.005),), apply_lidar=_spurious, extra=_EXTRA),
    Effect("lidar_frame_freeze", CHANNEL, "frames freeze: the sensor repeats its previous frame",
           (_prob("freeze_prob", 0.8),), apply_lidar=_freeze, extra=_EXTRA),
    # A moving sensor's frames taken delay_s before their stamps: residuals that follow
    # the sensor's velocity, where a mounting error's follow its pose.
    Effect("lidar_latency", CHANNEL, "frames are older than their stamps (a fixed time lag)",
           (EffectParam("delay_s", 0.0, -0.3, 0.3, "s", resolution=0.01, fd_step=0.01),),
           apply_lidar=_latency, extra=_DELAY_EXTRA),
    Effect("lidar_mount_miscalibration", CHANNEL,
           "the sensor is mounted rotated against its nominal frame (fixed roll, pitch, yaw)",
           (_angle("roll"), _angle("pitch"), _angle("yaw")), apply_lidar=_mount, extra=_EXTRA),
    Effect("lidar_mount_offset", CHANNEL,
           "the sensor is mounted shifted from its nominal origin (fixed x, y, z, sensor frame)",
           tuple(EffectParam(a, 0.0, -0.05, 0.05, "m", resolution=0.003, fd_step=0.002)
                 for a in "xyz"), apply_lidar=_offset, extra=_EXTRA),
)
"""The lidar effects, in the order reports list them."""
