"""The lidar replay's pose track and cast grid (``effects.replay.poses_at``, ``effects.casts``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from sparsetrav.perception.effects.casts import BASE_NODE, CONE_STEP, DELAY_STEP, _between
from sparsetrav.perception.effects.replay import poses_at


def _yaw_quat(a: float) -> list[float]:
    return [math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)]


def test_poses_at_interpolates_and_continues_the_track():
    t = np.array([0.0, 0.1, 0.2])
    pos = np.array([[0.0, 0.0, 1.0], [0.05, 0.0, 1.0], [0.1, 0.02, 1.0]])
    quat = np.array([_yaw_quat(0.0), _yaw_quat(0.02), _yaw_quat(0.06)])
    p, r = poses_at(t, pos, quat, np.array([0.1, 0.15, 0.25, -0.05]))
    want = torch.tensor([pos[1].tolist(), [0.075, 0.01, 1.0],  # at a stamp, between two
                         [0.125, 0.03, 1.0], [-0.025, 0.0, 1.0]],  # continued past the ends
                        dtype=p.dtype)
    assert torch.allclose(p, want, atol=1e-12)
    yaw = torch.atan2(r[:, 1, 0], r[:, 0, 0])
    assert torch.allclose(yaw, torch.tensor([0.02, 0.04, 0.08, -0.01], dtype=yaw.dtype),
                          atol=1e-12)  # constant rate along each step


def test_grid_weights_interpolate_linearly():
    assert _between(3.0) == [(3, 1.0)]
    (lo, wl), (hi, wh) = _between(8.25)
    assert (lo, hi) == (8, 9) and wl == pytest.approx(0.75) and wh == pytest.approx(0.25)
    (lo, wl), (hi, wh) = _between(-0.5)
    assert (lo, hi) == (-1, 0) and wl == pytest.approx(0.5)
    assert (round(1 / CONE_STEP), 0) == BASE_NODE and DELAY_STEP > 0
