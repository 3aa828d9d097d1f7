"""The training model's per-pixel range stages as expectations (what the replay predicts).

The replay compares many candidate configs on the same frames, and its finite
differences must see the parameter, not the dice. Drawn through
:meth:`TrainingNoise.ranges`, the count of uniforms a stage consumes depends on
its rates (the outliers' geometric gaps, the mixed pixels' weights), so a 1e-6
change of the outlier rate re-drew every later choice and a frame statistic
jumped by its whole Monte-Carlo noise (a spurious-return log: SSE 1216 at rate
0.03966, 1460 at 0.0396626). With fixed per-pixel uniforms the jumps shrank to
single pixels, ~13 outliers a frame, still steps the size of a floor between
finite-difference steps (the fit stopped at 0.37 of a hidden rate).

So the Bernoulli stages are not drawn: each pixel's outcome distribution is
carried in closed form, and the frame statistics are sums of per-pixel
expectations (ratio statistics as ratios of expected sums). Outcomes, in
:class:`TrainingNoise`'s order (tested against it):

* the range ``rho = dist + sigma z + bias`` (z one fixed normal draw per pixel:
  Gaussian noise stays Monte Carlo, it is smooth in sigma and bias);
* an edge pixel (gap to a 4-neighbour of the noise-free ranges > threshold) is
  dropped with ``p_drop``, else mixed with ``p_mix``: ``(1 - t) rho + t far``,
  t ~ U(0, t_max), a uniform range between rho and ``rho + t_max (far - rho)``;
* a return not dropped is an outlier with ``p_out``: corrupted (share c) to
  U(gate), else dropped.

Frame freezes are one Bernoulli per frame: their share is its probability.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.perception.lidar.grid_ops import farthest_neighbour, max_neighbour_gap
from sparsetrav.perception.lidar.noise_training import TrainingNoiseConfig

POINT = 1e-9  # m: a uniform narrower than this is a point mass (unmixed, t_max = 0)


class Footprint:
    """What the stages read of a cast, per pixel: distance (inf = miss), the largest gap
    to a 4-neighbour and the farthest neighbour's distance (both from the noise-free
    distances, as :class:`TrainingNoise` takes them), at the pixels ``index`` of the
    flattened (F, A, E) frames. The neighbour maps depend on the cast alone, so the
    candidates that share a cast share them."""

    def __init__(self, dist: torch.Tensor, index: torch.Tensor, max_range: float) -> None:
        self.dist = dist.reshape(-1)[index]
        self.gap = max_neighbour_gap(dist).reshape(-1)[index]
        self.far = farthest_neighbour(dist, max_range).reshape(-1)[index]


@dataclass
class Moments:
    """Per pixel, with d = range - clean range and "valid" = a return inside the gate:
    P(valid); P(close) and E[d 1close], E[d^2 1close] (valid, |d| < close); P(mixed)
    (valid, d > mixed). A measured frame has 0/1 indicators."""

    valid: torch.Tensor
    close: torch.Tensor
    d_close: torch.Tensor
    d2_close: torch.Tensor
    mixed: torch.Tensor

    def __add__(self, other: Moments) -> Moments:
        return Moments(*(a + b for a, b in zip(self.fields(), other.fields(), strict=True)))

    def scaled(self, w: torch.Tensor) -> Moments:
        return Moments(*(w * a for a in self.fields()))

    def fields(self) -> tuple[torch.Tensor, ...]:
        return tuple(getattr(self, name) for name in _FIELDS)


@dataclass(frozen=True)
class Thresholds:
    """close: |d| below it is range noise; mixed: d above it is a mixed edge return;
    gate: (low, high) [m]."""

    close: float
    mixed: float
    gate: tuple[float, float]


def _span(a, b, lo, hi, r0, width):
    """Of a uniform on [a, b] (width b - a > POINT), the share in [lo, hi] and the
    integrals of d and d^2 over it (d = u - r0), divided by the width."""
    low, high = torch.maximum(a, lo), torch.minimum(b, hi)
    high = torch.maximum(high, low)
    p = (high - low) / width
    m1 = ((high - r0) ** 2 - (low - r0) ** 2) / (2 * width)
    m2 = ((high - r0) ** 3 - (low - r0) ** 3) / (3 * width)
    return p, m1, m2


def uniform_moments(a: torch.Tensor, b: torch.Tensor, r0: torch.Tensor,
                    th: Thresholds) -> Moments:
    """Moments of a range uniform on [min(a, b), max(a, b)]; a point mass where it is
    narrower than POINT. Infinite ends (a miss) give no return."""
    lo_, hi_ = torch.minimum(a, b), torch.maximum(a, b)
    ok = torch.isfinite(hi_)
    lo_, hi_ = torch.where(ok, lo_, r0), torch.where(ok, hi_, r0)
    width = hi_ - lo_
    wide = width > POINT
    w = torch.where(wide, width, torch.ones_like(width))
    glow, ghigh = th.gate
    full = torch.full_like(r0, 1.0)

    def span(lo, hi):
        p, m1, m2 = _span(lo_, hi_, lo, hi, r0, w)
        # Point mass at lo_: its indicator and powers instead of the integrals.
        d = lo_ - r0
        inside = ((lo_ >= lo) & (lo_ <= hi)).to(r0.dtype)
        return (torch.where(wide, p, inside), torch.where(wide, m1, d * inside),
                torch.where(wide, m2, d * d * inside))

    g_lo, g_hi = glow * full, ghigh * full
    valid, _, _ = span(g_lo, g_hi)
    close, d_close, d2_close = span(torch.maximum(g_lo, r0 - th.close),
                                    torch.minimum(g_hi, r0 + th.close))
    mixed, _, _ = span(torch.maximum(g_lo, r0 + th.mixed), g_hi)
    okf = ok.to(r0.dtype)
    return Moments(valid * okf, close * okf, d_close * okf, d2_close * okf, mixed * okf)


def point_moments(r: torch.Tensor, r0: torch.Tensor, th: Thresholds) -> Moments:
    """:class:`Moments` of a range known exactly (a measured frame; the plain outcome):
    0/1 indicators, inf = no return."""
    low, high = th.gate
    valid = ((r >= low) & (r <= high)).to(r0.dtype)
    d = torch.where(valid > 0, r - r0, torch.zeros_like(r0))
    close = valid * (d.abs() <= th.close).to(r0.dtype)
    return Moments(valid, close, d * close, d * d * close, valid * (d >= th.mixed).to(r0.dtype))


_FIELDS = ("valid", "close", "d_close", "d2_close", "mixed")


class ExpectedStages:
    """The expected outcomes at a fixed set of pixels (clean ranges ``r0``, one fixed
    normal ``z`` each). The corrupted-return moments (U(gate) against r0) do not depend
    on the candidate: computed once."""

    def __init__(self, r0: torch.Tensor, z: torch.Tensor, th: Thresholds) -> None:
        self.r0, self.z, self.th = r0, z, th
        low, high = th.gate
        self.corrupt = uniform_moments(torch.full_like(r0, low), torch.full_like(r0, high), r0,
                                       th)

    def moments(self, cfg: TrainingNoiseConfig, foot: Footprint) -> Moments:
        """Per-pixel :class:`Moments` of the training model's ranges at the footprint's pixels."""
        r0, th, dist = self.r0, self.th, foot.dist
        if not cfg.enabled:
            return point_moments(dist, r0, th)
        hit = torch.isfinite(dist)
        rho = torch.where(hit, dist + cfg.range_sigma * self.z + cfg.range_bias, dist)
        edge = foot.gap > cfg.edge_threshold  # nan (no return) is False
        p_out = cfg.outlier_prob
        mixing = cfg.edge_mix_prob > 0 and cfg.mix_t_max > 0
        # Plain: not dropped, not mixed (mixing off: a mixed pixel keeps its range).
        plain = 1.0 - edge.to(r0.dtype) * (cfg.edge_drop_prob
                                           + (cfg.edge_mix_prob if mixing else 0.0))
        out = point_moments(rho, r0, th).scaled(plain * (1.0 - p_out))
        if mixing and bool(edge.any()):
            ids = edge.nonzero()[:, 0]  # only edge pixels mix: the uniforms on them alone
            end = rho[ids] + cfg.mix_t_max * (foot.far[ids] - rho[ids])
            mixed = uniform_moments(rho[ids], end, r0[ids], th)
            w = cfg.edge_mix_prob * (1.0 - p_out)
            for name, value in zip(_FIELDS, mixed.fields(), strict=True):
                getattr(out, name).index_add_(0, ids, w * value)
        if p_out > 0 and cfg.outlier_corrupt_fraction > 0:
            keep = 1.0 - edge.to(r0.dtype) * cfg.edge_drop_prob
            share = keep * hit.to(r0.dtype) * (p_out * cfg.outlier_corrupt_fraction)
            out = out + self.corrupt.scaled(share)
        return out


def freeze_share(cfg: TrainingNoiseConfig, frames: int) -> torch.Tensor:
    """(frames,) probability that each frame of a log repeats its predecessor (first: 0)."""
    p = cfg.freeze_prob if cfg.enabled else 0.0
    share = torch.full((frames,), float(p), dtype=torch.float64)
    share[0] = 0.0  # the first frame has no predecessor to repeat
    return share
