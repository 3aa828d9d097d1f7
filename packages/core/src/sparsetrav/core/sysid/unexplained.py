"""Structure no accepted effect explains: where the residual stays above its own noise floor.

The noise floor of a residual series is estimated from its sample-to-sample
differences (for white noise std(diff)/√2 equals the std); a model error is
slow next to the sensor noise, so its RMS exceeds that floor. A row (joint,
battery, lidar statistic) is flagged when its ratio passes its threshold: the
larger of ``RATIO`` and the row's null threshold, measured on null logs where
the baseline's own replay misfits (``null_ratios.json``, written by
:mod:`.null_calibration`); then the time windows where it holds are listed.
"""

from __future__ import annotations

import functools
import json
import pathlib

import numpy as np

RATIO = 2.0
WINDOW_S = 2.0
MAX_WINDOWS = 6
TABLE = pathlib.Path(__file__).with_name("null_ratios.json")


@functools.lru_cache(maxsize=1)
def _null_table() -> dict[str, dict[str, float]]:
    if not TABLE.is_file():
        return {}
    return json.loads(TABLE.read_text()).get("thresholds", {})


def threshold(channel: str | None, row: str | None) -> float:
    """Flag threshold of ``row`` on ``channel``: max(RATIO, its null threshold)."""
    null = _null_table().get(channel or "", {}).get(row or "", 0.0)
    return max(RATIO, float(null))


def ratio(x: np.ndarray) -> float:
    """Residual RMS over its difference-based noise floor."""
    return _ratio(x)[1]


def _ratio(x: np.ndarray) -> tuple[float, float]:
    rms = float(np.sqrt(np.mean(x ** 2)))
    floor = float(np.std(np.diff(x)) / np.sqrt(2)) if x.size > 2 else rms
    return rms, rms / max(floor, 1e-12)


def _row_name(channel: str | None, names, j: int) -> str | None:
    if j < 0:
        return channel
    return names[j] if names is not None and j < len(names) else None


def structured(residual: np.ndarray, joint: np.ndarray, channel: str | None = None,
               names=None) -> bool:
    """Whether any row's residual stays above its threshold (:func:`threshold`)."""
    return any(_ratio(residual[joint == j])[1] >= threshold(channel, _row_name(channel, names, j))
               for j in np.unique(joint))


def find_unexplained(channel: str, residual: np.ndarray, times: np.ndarray, joint: np.ndarray,
                     joint_names: tuple[str, ...]) -> list[dict]:
    """Entries ``{"channel", "where": {"joints", "windows_s"}, "residual"}`` (maybe empty)."""
    flagged, windows, rms_all = [], set(), []
    for j in np.unique(joint):
        rows = joint == j
        x, t = residual[rows], times[rows]
        rms, ratio_j = _ratio(x)
        limit = threshold(channel, _row_name(channel, joint_names, j))
        if ratio_j < limit:
            continue
        flagged.append(joint_names[j] if j >= 0 else channel)
        rms_all.append(rms)
        for start in np.arange(t.min(), t.max(), WINDOW_S):
            sel = (t >= start) & (t < start + WINDOW_S)
            if sel.sum() > 4 and _ratio(x[sel])[1] >= limit:
                windows.add(round(float(start), 3))
    if not flagged:
        return []
    wins = sorted(windows)[:MAX_WINDOWS]
    return [{"channel": channel,
             "where": {"joints": flagged,
                       "windows_s": [[w, round(w + WINDOW_S, 3)] for w in wins]},
             "residual": float(np.sqrt(np.mean(np.square(rms_all))))}]
