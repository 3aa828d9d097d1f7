"""Lidar effects of the sysid library: neutral is bit-identical, each changes what it claims."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from sparsetrav.core.sysid.library import load_library
from sparsetrav.perception.effects.library import LIDAR_EFFECTS
from sparsetrav.perception.lidar.noise_training import TrainingNoise
from sparsetrav.perception.lidar.raycast import LidarConfig
from sparsetrav.perception.lidar.scan_pattern import E1RScanConfig, ray_directions

N = 8


def _scene() -> torch.Tensor:
    """(N, A, E, 1) distances: a wall at 1.0 m, its upper third at 1.25 m (depth edges)."""
    a, e = ray_directions(E1RScanConfig()).shape[:2]
    dist = torch.full((N, a, e, 1), 1.0, dtype=torch.float64)
    dist[:, :, 2 * e // 3:] = 1.25
    return dist


def _run(cfg: LidarConfig, seed: int = 0):
    dirs = torch.as_tensor(ray_directions(cfg.scan), dtype=torch.float64)
    noise = TrainingNoise(cfg.noise, dirs, N, cfg.range_gate, torch.Generator().manual_seed(seed))
    ids = torch.arange(N)
    _, mount, rays = noise.rays(ids)
    dist = _scene()
    r, _ = noise.ranges(ids, dist, torch.zeros(dist.shape, dtype=torch.long))
    freeze = noise.freeze(torch.arange(4000))
    return rays, mount, r, freeze


def _with(name: str, **params) -> LidarConfig:
    effect = load_library()[name]
    return effect.apply_lidar(LidarConfig(), effect.check(params))


def test_registered_on_the_lidar_channel():
    library = load_library()
    for effect in LIDAR_EFFECTS:
        assert library[effect.name].channel == "lidar"
        assert "channel" in library[effect.name].extra


@pytest.mark.parametrize("effect", LIDAR_EFFECTS, ids=lambda e: e.name)
def test_neutral_is_bit_identical(effect):
    base = LidarConfig()
    cfg = effect.apply_lidar(base, effect.neutral())
    assert cfg == base
    for x, y in zip(_run(base), _run(cfg), strict=True):
        if x is None:
            assert y is None
        else:
            assert torch.equal(torch.nan_to_num(x, posinf=-9.0), torch.nan_to_num(y, posinf=-9.0))


def test_zero_hooks_match_a_config_without_them():
    base = LidarConfig()
    explicit = dataclasses.replace(base, noise=dataclasses.replace(
        base.noise, range_bias=0.0, calib_fixed_rpy=(0.0, 0.0, 0.0)))
    assert torch.equal(torch.nan_to_num(_run(base)[2]), torch.nan_to_num(_run(explicit)[2]))


def _interior(r):
    rows = r[:, :, : r.shape[2] // 2]
    return rows[torch.isfinite(rows)]


def test_range_bias_shifts_returns():
    base, biased = _run(LidarConfig())[2], _run(_with("lidar_range_bias", bias=0.05))[2]
    assert float(_interior(biased).mean() - _interior(base).mean()) == pytest.approx(0.05, abs=2e-3)


def test_range_noise_adds_in_quadrature():
    r = _run(_with("lidar_range_noise", sigma=0.03))[2]
    close = _interior(r)
    close = close[(close - 1.0).abs() < 0.2]
    assert float(close.std()) == pytest.approx(math.hypot(0.02, 0.03), rel=0.05)


def _edge_rows(r):
    e = r.shape[2]
    return r[:, :, 2 * e // 3 - 1: 2 * e // 3 + 1]


def test_edge_dropout_drops_more_edge_pixels():
    def dropped(cfg):
        return float((~torch.isfinite(_edge_rows(_run(cfg)[2]))).double().mean())
    assert dropped(_with("lidar_edge_dropout", drop_prob=0.4)) > dropped(LidarConfig()) + 0.3


def test_beam_divergence_scales_the_cone_alone():
    cfg = _with("lidar_beam_divergence", cone_scale=2.0)
    assert cfg.noise == dataclasses.replace(LidarConfig().noise,
                                            cone_angle=2 * LidarConfig().noise.cone_angle)


def test_edge_bleed_mixes_more_and_keeps_the_cone():
    cfg = _with("lidar_edge_bleed", mix_prob=0.4)
    assert cfg.noise.cone_angle == LidarConfig().noise.cone_angle
    assert cfg.noise.edge_mix_prob == pytest.approx(LidarConfig().noise.edge_mix_prob + 0.4)

    def mixed(c):  # near-side edge returns pulled towards the far surface (1.0 -> 1.25 m)
        r = _edge_rows(_run(c)[2])
        return float(((r > 1.07) & (r < 1.18)).double().mean())
    assert mixed(cfg) > mixed(LidarConfig()) + 0.1


def test_spurious_returns_corrupt_more_returns():
    def off(cfg):
        r = _interior(_run(cfg)[2])
        return float(((r - 1.0).abs() > 0.1).double().mean())
    assert off(_with("lidar_spurious_returns", rate=0.05)) > off(LidarConfig()) + 0.03


def test_frame_freeze_freezes_more_frames():
    base = float(_run(LidarConfig())[3].double().mean())
    more = float(_run(_with("lidar_frame_freeze", freeze_prob=0.3))[3].double().mean())
    assert more - base == pytest.approx(0.3, abs=0.04)


def test_latency_is_replay_only():
    """The simulator's lidar casts at the current pose: a frame latency leaves its config
    as it is and goes to fitted.yaml's replay_only (the replay reads ``frame_delay``)."""
    from sparsetrav.core.sysid.extension import replay_only

    effect = load_library()["lidar_latency"]
    assert _with("lidar_latency", delay_s=0.1) == LidarConfig()
    assert replay_only(effect) and effect.extra["frame_delay"] == "delay_s"


def test_mount_miscalibration_rotates_the_rays():
    cfg = _with("lidar_mount_miscalibration", roll=0.0, pitch=0.05, yaw=0.0)
    mount = _run(dataclasses.replace(cfg, noise=dataclasses.replace(
        cfg.noise, calib_rotation=0.0)))[1]
    assert mount is not None
    # Ry(pitch): the boresight x tips by the pitch angle in the x-z plane.
    tipped = mount[0] @ torch.tensor([1.0, 0.0, 0.0], dtype=mount.dtype)
    assert float(torch.atan2(-tipped[2], tipped[0])) == pytest.approx(0.05, abs=1e-9)


def test_bounds_are_checked():
    effect = load_library()["lidar_range_bias"]
    with pytest.raises(ValueError, match="bias"):
        effect.check({"bias": 0.5})


def test_replay_expectations_match_the_training_model_draws():
    """The lidar replay's closed-form pixel outcomes (``effects.expected``) against the mean of
    TrainingNoise draws: same stages, order and rates (drop, mix, outliers, noise, bias)."""
    from sparsetrav.perception.effects.expected import (
        ExpectedStages,
        Footprint,
        Thresholds,
        point_moments,
    )

    base = LidarConfig()
    cfg = dataclasses.replace(base.noise, edge_drop_prob=0.3, edge_mix_prob=0.4,
                              outlier_prob=0.1, range_bias=0.01, cone_angle=0.0,
                              calib_rotation=0.0, calib_position=0.0)
    th = Thresholds(close=0.1, mixed=0.05, gate=base.range_gate)
    dist = _scene()[:1, ..., 0]
    index = torch.arange(dist.numel())
    r0 = dist.reshape(-1)
    z = torch.randn(r0.shape, generator=torch.Generator().manual_seed(3), dtype=torch.float64)
    want = ExpectedStages(r0, z, th).moments(cfg, Footprint(dist, index, cfg.max_range))
    reps = 64
    dirs = torch.as_tensor(ray_directions(base.scan), dtype=torch.float64)
    noise = TrainingNoise(cfg, dirs, reps, base.range_gate, torch.Generator().manual_seed(4))
    many = dist.expand(reps, *dist.shape[1:])[..., None].contiguous()
    r, _ = noise.ranges(torch.arange(reps), many, torch.zeros(many.shape, dtype=torch.long))
    r = r.masked_fill((r < th.gate[0]) | (r > th.gate[1]), float("inf")).reshape(reps, -1)
    got = [point_moments(r[k], r0, th) for k in range(reps)]
    edge = torch.zeros(dist.shape[1:], dtype=torch.bool)
    e = dist.shape[2]
    edge[:, 2 * e // 3 - 1: 2 * e // 3 + 1] = True
    for mask, name in ((edge.reshape(-1), "edge"), (~edge.reshape(-1), "interior")):
        for field in ("valid", "close", "mixed", "d_close", "d2_close"):
            exp = float(getattr(want, field)[mask].mean())
            mc = float(torch.stack([getattr(g, field)[mask] for g in got]).mean())
            assert mc == pytest.approx(exp, abs=0.01), f"{name} {field}: draws {mc} vs {exp}"
