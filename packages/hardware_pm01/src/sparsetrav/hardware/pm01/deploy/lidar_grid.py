"""A driver's lidar frame → the policy's lidar observation (A, E, 4), as in the simulation.

The simulated E1R (``sparsetrav.perception.lidar``) samples native node
``b·d + d//2`` on both axes (decimation d = 4), keeps the top E elevations
(brachiation: 35 of 48), and reports per node (x, y, z, range) in the mounted
sensor frame, with every channel set to the invalid value (-1) when the range
is outside the gate [0.3, 1.5] m or there is no return. A real driver gives an
organized native cloud (144 × 192, NaN = no return); a bridge may pre-decimate
it to 36 × 48 by plain slicing ``[2::4, 2::4]`` (the decimated nodes *are*
native nodes). :func:`policy_grid` takes either and applies the same
selection and gate, so the observation on the robot is built as in training.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LidarLayout:
    """The robot's lidar as mounted (the E1R in portrait: 144 azimuth × 192 elevation nodes).

    Attributes:
        native_shape: (azimuth, elevation) native node counts.
        decimation: d; the policy sees native node ``b·d + d//2`` on both axes.
        refresh_hz: frame rate [Hz].
    """

    native_shape: tuple[int, int] = (144, 192)
    decimation: int = 4
    refresh_hz: float = 10.0

    def __post_init__(self) -> None:
        if any(n % self.decimation for n in self.native_shape):
            raise ValueError(f"LidarLayout.decimation={self.decimation} must divide "
                             f"native_shape={self.native_shape}")

    @property
    def decimated_shape(self) -> tuple[int, int]:
        """(36, 48) for the E1R."""
        return (self.native_shape[0] // self.decimation, self.native_shape[1] // self.decimation)

    def shape_of(self, grid: str) -> tuple[int, int]:
        """(H, W) of a ``native`` or ``decimated`` frame."""
        if grid == "native":
            return self.native_shape
        if grid == "decimated":
            return self.decimated_shape
        raise ValueError(f"lidar grid {grid!r}: choose 'native' or 'decimated'")


@dataclass(frozen=True)
class GridSpec:
    """The policy's lidar observation (metadata ``lidar`` block).

    Attributes:
        grid_shape: (A, E), e.g. (36, 35); E counts the top decimated elevations kept.
        range_gate: (low, high) [m]; invalid_value: written to all 4 channels.
    """

    grid_shape: tuple[int, int]
    range_gate: tuple[float, float]
    invalid_value: float

    @classmethod
    def from_metadata(cls, lidar: dict) -> GridSpec:
        return cls(tuple(int(v) for v in lidar["grid_shape"]),
                   tuple(float(v) for v in lidar["range_gate"]), float(lidar["invalid_value"]))


def check_layout(layout: LidarLayout, spec: GridSpec) -> None:
    """Refuse a policy grid this lidar cannot produce (the metadata's lidar layout check)."""
    a, e = spec.grid_shape
    da, de = layout.decimated_shape
    if a != da or not 1 <= e <= de:
        raise ValueError(
            f"metadata.lidar.grid_shape={[a, e]} cannot come from this lidar: native "
            f"{list(layout.native_shape)} decimated by {layout.decimation} gives {[da, de]} "
            f"(the policy may keep the top <= {de} elevations of {da} azimuths); export the "
            "policy for this robot's lidar or fix the deploy lidar layout")


def policy_grid(points: np.ndarray, layout: LidarLayout, spec: GridSpec,
                out: np.ndarray | None = None) -> np.ndarray:
    """(A, E, 4) float32 observation from a native or decimated (H, W, 3) frame.

    NaN or non-finite points and ranges outside the gate become ``invalid_value``
    in all four channels.
    """
    if points.ndim != 3 or points.shape[2] != 3:
        raise ValueError(f"lidar points have shape {points.shape}; expected (H, W, 3)")
    shape = tuple(points.shape[:2])
    d = layout.decimation
    if shape == layout.native_shape:
        points = points[d // 2::d, d // 2::d]
    elif shape != layout.decimated_shape:
        raise ValueError(f"lidar frame is {list(shape)}; this lidar sends native "
                         f"{list(layout.native_shape)} or decimated "
                         f"{list(layout.decimated_shape)} frames")
    a, e = spec.grid_shape
    points = points[:a, points.shape[1] - e:]  # the top E elevations (index grows upward)
    if out is None:
        out = np.empty((a, e, 4), dtype=np.float32)
    out[..., :3] = points
    with np.errstate(invalid="ignore"):
        rng = np.sqrt(np.einsum("aei,aei->ae", out[..., :3], out[..., :3]))
        low, high = spec.range_gate
        invalid = ~((rng >= low) & (rng <= high))  # NaN compares False: invalid
    out[..., 3] = rng
    out[invalid] = spec.invalid_value
    return out
