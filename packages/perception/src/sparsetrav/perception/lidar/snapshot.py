"""One E1R frame of a built-in scene, as PNG (range image + 3D points), PLY and JSON.

``sparsetrav lidar snapshot`` calls :func:`take_snapshot`. The robot is put in
its scene's keyframe pose (plus optional joint overrides, e.g. an arm
reaching for the next bar), outputs are computed without stepping physics,
and one frame is cast. The JSON counts valid returns, returns on bars (geoms
whose name starts with ``bar_prefix``), on the terrain at large, and self-hits
(geoms of the robot's own bodies), with a per-geom breakdown.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass
from typing import Literal

import numpy as np
import torch

from sparsetrav.core.figures import write_figure
from sparsetrav.core.sim.layout import ModelLayout
from sparsetrav.perception.lidar.export import valid_points, write_ply
from sparsetrav.perception.lidar.raycast import LidarConfig, LidarSensor
from sparsetrav.perception.lidar.scan_pattern import (
    BRACHIATION_SCAN,
    DUCKING_SCAN,
    E1RScanConfig,
)

GRIDS: dict[str, E1RScanConfig] = {
    "native": E1RScanConfig(decimation=1),
    "brachiation": BRACHIATION_SCAN,
    "ducking": DUCKING_SCAN,
}


@dataclass(frozen=True)
class SnapshotConfig:
    """Which scene, which noise model, which grid, and where the outputs go."""

    out: pathlib.Path = pathlib.Path("outputs/lidar")
    robot: str = "pm01"
    scene: str = "standing"
    """A built-in scene of the robot (pm01: standing, hanging)."""
    terrain: str | None = "ladder"
    """A registered terrain added to the scene, or None."""
    model: Literal["clean", "training", "validation"] = "clean"
    grid: Literal["native", "brachiation", "ducking"] = "native"
    seed: int = 0
    """Terrain sampling and noise seed."""
    joints: tuple[tuple[str, float], ...] = ()
    """(joint name, angle [rad]) set on top of the keyframe pose."""
    bar_prefix: str = "ladder/bar"
    """Geoms whose name starts with this count as bars."""
    terrain_prefix: str = "ladder/"
    """Geoms whose name starts with this count as terrain (bars, rails, posts, clutter)."""

    def __post_init__(self) -> None:
        if self.grid not in GRIDS:
            raise ValueError(f"SnapshotConfig.grid={self.grid!r}: use one of {sorted(GRIDS)}")
        if self.model not in ("clean", "training", "validation"):
            raise ValueError(f"SnapshotConfig.model={self.model!r}: use clean, training or "
                             "validation")


def _stem(cfg: SnapshotConfig) -> str:
    parts = [cfg.scene] + ([cfg.terrain] if cfg.terrain else []) + [cfg.grid, cfg.model]
    return "_".join(parts)


def capture(cfg: SnapshotConfig) -> tuple[np.ndarray, np.ndarray, dict, ModelLayout]:
    """Cast one frame: (frame (A, E, 4), geom ids (A, E), stats, the scene's layout)."""
    from sparsetrav.core.plugins import get_registry
    from sparsetrav.core.scene_hold import HoldConfig, build_scene_model
    from sparsetrav.core.sim import CpuBackend, SimConfig

    registry = get_registry()
    robot = registry.get("robot", cfg.robot)
    hold = HoldConfig(robot=cfg.robot, scene=cfg.scene, terrain=cfg.terrain, seed=cfg.seed)
    model, _info = build_scene_model(robot, hold, registry)
    backend = CpuBackend(model, 1, SimConfig(nthread=1))
    backend.reset(keyframe=robot.scene_keyframes[cfg.scene])
    layout = backend.layout
    for name, angle in cfg.joints:
        backend.qpos[0, int(layout.jnt_qposadr[layout.joint(name)])] = float(angle)
    backend.forward()
    lidar = LidarConfig(scan=GRIDS[cfg.grid], site=robot.lidar_site or "lidar", model=cfg.model,
                        dtype="float64")
    sensor = LidarSensor(lidar, backend, generator=torch.Generator().manual_seed(cfg.seed))
    frame = sensor.update()
    data, geom = frame.data[0].numpy(), frame.geom[0].numpy()
    return data, geom, _stats(cfg, layout, data, geom), layout


def robot_geom_ids(layout: ModelLayout) -> set[int]:
    """Geoms on the bodies of the robot (the tree of the floating base)."""
    root = layout.body_rootid[layout.floating_base_body()]
    return {g for g in range(layout.ngeom) if layout.body_rootid[layout.geom_bodyid[g]] == root}


def _stats(cfg: SnapshotConfig, layout: ModelLayout, data: np.ndarray,
           geom: np.ndarray) -> dict:
    names = layout.geom_names
    robot_geoms = robot_geom_ids(layout)
    ids, counts = np.unique(geom[geom >= 0], return_counts=True)
    per_geom = {names[i] or f"geom_{i}": int(c) for i, c in zip(ids, counts, strict=True)}
    valid = data[..., 3] >= 0
    ranges = data[..., 3][valid]
    return {
        "scene": cfg.scene, "terrain": cfg.terrain, "model": cfg.model, "grid": cfg.grid,
        "shape": list(geom.shape), "seed": cfg.seed,
        "joints": {name: angle for name, angle in cfg.joints},
        "valid_returns": int(valid.sum()),
        "returns_on_bars": int(sum(c for i, c in zip(ids, counts, strict=True)
                                   if names[i].startswith(cfg.bar_prefix))),
        "returns_on_terrain": int(sum(c for i, c in zip(ids, counts, strict=True)
                                      if names[i].startswith(cfg.terrain_prefix))),
        "self_hits": int(sum(c for i, c in zip(ids, counts, strict=True) if i in robot_geoms)),
        "range_min_m": float(ranges.min()) if ranges.size else None,
        "range_max_m": float(ranges.max()) if ranges.size else None,
        "per_geom": per_geom,
    }


def render_png(data: np.ndarray, geom: np.ndarray, stats: dict, names: dict[int, str],
               path: pathlib.Path, bar_prefix: str, robot_ids: set[int]) -> pathlib.Path:
    """Range image (as seen from behind the sensor) and a 3D scatter coloured by what was hit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.where(data[..., 3] >= 0, data[..., 3], np.nan)
    # Rows: elevation from the top down; columns: azimuth from the left (+y) to the right.
    image = rng.T[::-1, ::-1]
    fig = plt.figure(figsize=(13, 6))
    ax = fig.add_subplot(1, 2, 1)
    shown = ax.imshow(image, cmap="viridis", interpolation="nearest", aspect="equal")
    fig.colorbar(shown, ax=ax, label="range [m] (blank: no return)", shrink=0.8)
    ax.set_title(f"{stats['scene']} {stats['grid']} {stats['model']}: "
                 f"{stats['valid_returns']} returns, {stats['returns_on_bars']} on bars")
    ax.set_xlabel("azimuth node (left of the robot at left)")
    ax.set_ylabel("elevation node (top at top)")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    valid = data[..., 3] >= 0
    pts, hit = data[valid][:, :3], geom[valid]
    is_bar = np.array([names.get(int(g), "").startswith(bar_prefix) for g in hit], dtype=bool)
    is_self = np.array([int(g) in robot_ids for g in hit], dtype=bool)
    other = ~(is_bar | is_self)
    for mask, colour, label in ((other, "0.6", "other"), (is_bar, "tab:red", "bars"),
                                (is_self, "tab:blue", "robot (self-hits)")):
        if mask.any():
            ax3.scatter(*pts[mask].T, s=2, c=colour, label=f"{label} ({int(mask.sum())})")
    ax3.scatter([0], [0], [0], marker="^", s=40, c="k", label="sensor")
    ax3.set_xlabel("x (boresight) [m]")
    ax3.set_ylabel("y (left) [m]")
    ax3.set_zlabel("z (up) [m]")
    ax3.set_box_aspect((1, 1, 1))
    span = 1.6
    ax3.set_xlim(0, span)
    ax3.set_ylim(-span / 2, span / 2)
    ax3.set_zlim(-span / 2, span / 2)
    ax3.view_init(elev=15, azim=-150)
    ax3.legend(loc="upper left", fontsize=8)
    return write_figure(fig, path, dpi=110)


def take_snapshot(cfg: SnapshotConfig) -> dict:
    """Capture, write ``<stem>.png``, ``.ply`` and ``.json`` under ``cfg.out``; return the stats
    with a ``files`` entry."""
    data, geom, stats, layout = capture(cfg)
    robot_ids = robot_geom_ids(layout)
    names = dict(enumerate(layout.geom_names))
    out = pathlib.Path(cfg.out)
    stem = _stem(cfg)
    files = {
        "png": str(render_png(data, geom, stats, names, out / f"{stem}.png", cfg.bar_prefix,
                              robot_ids)),
        "ply": str(write_ply(data, out / f"{stem}.ply")),
    }
    stats["points_written"] = len(valid_points(data))
    stats["files"] = {**files, "json": str(out / f"{stem}.json")}
    (out / f"{stem}.json").write_text(json.dumps(stats, indent=2))
    return stats
