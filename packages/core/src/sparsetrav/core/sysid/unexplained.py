"""Structure no accepted effect explains: where the residual stays above its own noise floor.

The noise floor of a residual series is estimated from its sample-to-sample
differences (for white noise std(diff)/√2 equals the std); a model error is
slow next to the sensor noise, so its RMS exceeds that floor. Flagged: joints
whose ratio passes ``RATIO`` and, for them, the time windows where it does.
"""

from __future__ import annotations

import numpy as np

RATIO = 2.0
WINDOW_S = 2.0
MAX_WINDOWS = 6


def _ratio(x: np.ndarray) -> tuple[float, float]:
    rms = float(np.sqrt(np.mean(x ** 2)))
    floor = float(np.std(np.diff(x)) / np.sqrt(2)) if x.size > 2 else rms
    return rms, rms / max(floor, 1e-12)


def structured(residual: np.ndarray, joint: np.ndarray) -> bool:
    """Whether any joint's residual stays above ``RATIO`` times its noise floor."""
    return any(_ratio(residual[joint == j])[1] >= RATIO for j in np.unique(joint))


def find_unexplained(channel: str, residual: np.ndarray, times: np.ndarray, joint: np.ndarray,
                     joint_names: tuple[str, ...]) -> list[dict]:
    """Entries ``{"channel", "where": {"joints", "windows_s"}, "residual"}`` (maybe empty)."""
    flagged, windows, rms_all = [], set(), []
    for j in np.unique(joint):
        rows = joint == j
        x, t = residual[rows], times[rows]
        rms, ratio = _ratio(x)
        if ratio < RATIO:
            continue
        flagged.append(joint_names[j] if j >= 0 else channel)
        rms_all.append(rms)
        for start in np.arange(t.min(), t.max(), WINDOW_S):
            sel = (t >= start) & (t < start + WINDOW_S)
            if sel.sum() > 4 and _ratio(x[sel])[1] >= RATIO:
                windows.add(round(float(start), 3))
    if not flagged:
        return []
    wins = sorted(windows)[:MAX_WINDOWS]
    return [{"channel": channel,
             "where": {"joints": flagged,
                       "windows_s": [[w, round(w + WINDOW_S, 3)] for w in wins]},
             "residual": float(np.sqrt(np.mean(np.square(rms_all))))}]
