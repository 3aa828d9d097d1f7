"""Fitting machinery: bounded Gauss-Newton with batched finite differences, folds, blocks.

A candidate set on one channel has a parameter vector θ (its continuous
parameters) and at most one integer parameter, searched exhaustively. One
channel pass evaluates many θ at once (the channels batch candidates), so a
Gauss-Newton iteration for all K folds plus the full-data fit costs one pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import lfilter

from sparsetrav.core.sysid.channels import Channel
from sparsetrav.core.sysid.effect import Effect

GN_ITERATIONS = 2  # the library's effects are near-linear in θ: one step lands
FD_STEP = 1e-3  # finite-difference step, fraction of each parameter's bound width


@dataclass
class Fit:
    """Result of fitting a set of effects on a channel.

    Attributes:
        values: effect -> param -> value (the full-data fit).
        residual: (R,) residual at ``values``.
        jacobian: (R, p) d residual / d θ at ``values`` (continuous params only).
        fold_sse: (K,) held-out sum of squares of each fold, fitted on the others.
        fold_residual: (R,) held-out residual (each row from its fold's fit).
    """

    values: dict[str, dict[str, float]]
    residual: np.ndarray
    jacobian: np.ndarray
    fold_sse: np.ndarray
    fold_residual: np.ndarray


def folds_of(times: np.ndarray, k: int) -> np.ndarray:
    """(R,) fold index 0..k-1 of each row: k contiguous time blocks."""
    edges = np.linspace(times.min(), times.max() + 1e-9, k + 1)
    return np.clip(np.searchsorted(edges, times, side="right") - 1, 0, k - 1)


class _Space:
    """θ <-> effect values for a set of effects (continuous part + one integer grid)."""

    def __init__(self, effects: list[Effect]):
        self.effects = effects
        self.cont = [(e.name, p) for e in effects for p in e.params if not p.integer]
        self.ints = [(e.name, p) for e in effects for p in e.params if p.integer]
        if len(self.ints) > 1:
            raise ValueError("at most one integer parameter per fit")
        self.low = np.array([p.low for _, p in self.cont])
        self.high = np.array([p.high for _, p in self.cont])
        self.step = np.array([p.fd_step if p.fd_step is not None
                              else FD_STEP * (p.high - p.low) for _, p in self.cont])

    def grid(self) -> list[int | None]:
        if not self.ints:
            return [None]
        p = self.ints[0][1]
        return list(range(int(p.low), int(p.high) + 1))

    def theta0(self, start: dict | None) -> np.ndarray:
        return np.array([(start or {}).get(n, {}).get(p.name, p.neutral) for n, p in self.cont])

    def values(self, theta: np.ndarray, integer: int | None) -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {e.name: {} for e in self.effects}
        for (name, p), v in zip(self.cont, theta, strict=True):
            out[name][p.name] = float(v)
        if integer is not None:
            name, p = self.ints[0]
            out[name][p.name] = int(integer)
        return out


def _gn_step(theta, r, jac, weight, low, high):
    """One bounded Gauss-Newton step on the rows with ``weight`` 1 (0 = held out)."""
    a = jac * weight[:, None]
    lhs = a.T @ jac + 1e-12 * np.eye(len(theta))
    try:
        delta = np.linalg.solve(lhs, a.T @ r)
    except np.linalg.LinAlgError:  # exactly collinear columns (met on a backlash log)
        delta = np.linalg.lstsq(lhs, a.T @ r, rcond=None)[0]
    return np.clip(theta - delta, low, high)


def _perturbed(space: _Space, th: np.ndarray, i: int) -> tuple[np.ndarray, float]:
    h = space.step[i] if th[i] + space.step[i] <= space.high[i] else -space.step[i]
    pert = th.copy()
    pert[i] += h
    return pert, h


def _evaluate(channel: Channel, cands: list[dict]) -> np.ndarray:
    """``channel.residuals(cands)``, each distinct candidate replayed once.

    All fold fits start from the same θ, so a first iteration's candidates repeat
    once per fold; a replay pass (the dynamics channel above all) is the cost.
    """
    keys = [tuple(sorted((n, tuple(sorted(v.items()))) for n, v in c.items())) for c in cands]
    first: dict[tuple, int] = {}
    for i, key in enumerate(keys):
        first.setdefault(key, i)
    res = channel.residuals([cands[i] for i in first.values()])
    slot = {key: n for n, key in enumerate(first)}
    return res[[slot[key] for key in keys]]


def fit_many(channel: Channel, effect_sets: list[list[Effect]], folds: np.ndarray,
             fixed: dict | None = None, start: dict | None = None) -> list[Fit]:
    """Fit each set of effects (jointly) on ``channel``, full data and leave-one-fold-out.

    All sets advance in lockstep so that each Gauss-Newton iteration is one batched
    channel pass. ``fixed`` effect values are held; ``start`` seeds θ.
    """
    fixed = fixed or {}
    k = int(folds.max()) + 1
    weights = [(folds != i).astype(float) for i in range(k)] + [np.ones(folds.shape)]
    tracks = []  # (set index, space, integer value, thetas per subset)
    for si, effects in enumerate(effect_sets):
        space = _Space(effects)
        for integer in space.grid():
            tracks.append((si, space, integer, [space.theta0(start) for _ in weights]))
    iterations = getattr(channel, "gn_iterations", GN_ITERATIONS)
    iterations = iterations if any(t[1].cont for t in tracks) else 0
    # Channels with costly replays (dynamics) let every fold follow the full-data fit
    # until the last iteration, which is each fold's own step from there: identical
    # candidates replay once (_evaluate), so an iteration costs one fit, not k + 1.
    shared = bool(getattr(channel, "shared_jacobian", False))
    jacs: dict[tuple[int, int], np.ndarray] = {}
    for it in range(iterations):
        cands, index = [], []
        for ti, (_, space, integer, thetas) in enumerate(tracks):
            for s, th in enumerate(thetas):
                cands.append({**fixed, **space.values(th, integer)})
                index.append((ti, s, -1, 0.0))
                for i in range(len(space.cont)):
                    pert, h = _perturbed(space, th, i)
                    cands.append({**fixed, **space.values(pert, integer)})
                    index.append((ti, s, i, h))
        res = _evaluate(channel, cands)
        base = {(ti, s): res[n] for n, (ti, s, i, _) in enumerate(index) if i < 0}
        for n, (ti, s, i, h) in enumerate(index):
            if i >= 0:
                space = tracks[ti][1]
                jac = jacs.setdefault((ti, s), np.zeros((res.shape[1], len(space.cont))))
                jac[:, i] = (res[n] - base[(ti, s)]) / h
        for ti, (_, space, _, thetas) in enumerate(tracks):
            if not space.cont:
                continue
            if shared and it < iterations - 1:
                full = _gn_step(thetas[k], base[(ti, k)], jacs[(ti, k)], weights[k],
                                space.low, space.high)
                thetas[:] = [full.copy() for _ in weights]
                continue
            for s in range(len(weights)):
                thetas[s] = _gn_step(thetas[s], base[(ti, s)], jacs[(ti, s)], weights[s],
                                     space.low, space.high)
    cands = [{**fixed, **space.values(th, integer)}
             for _, space, integer, thetas in tracks for th in thetas]
    final = _evaluate(channel, cands).reshape(len(tracks), len(weights), -1)
    best: dict[tuple[int, int], tuple] = {}
    for ti, (si, space, integer, thetas) in enumerate(tracks):
        for s in range(len(weights)):
            sse = float(np.sum(weights[s] * final[ti, s] ** 2))
            if (si, s) not in best or sse < best[(si, s)][0]:
                jac = jacs.get((ti, s), np.zeros((final.shape[2], len(space.cont))))
                best[(si, s)] = (sse, thetas[s], integer, final[ti, s], jac, space)
    fits = []
    for si in range(len(effect_sets)):
        fold_residual = np.zeros(folds.shape)
        fold_sse = np.zeros(k)
        for i in range(k):
            held = folds == i
            fold_residual[held] = best[(si, i)][3][held]
            fold_sse[i] = float(np.sum(best[(si, i)][3][held] ** 2))
        _, theta, integer, r_all, jac_all, space = best[(si, k)]
        fits.append(Fit(values=space.values(theta, integer), residual=r_all, jacobian=jac_all,
                        fold_sse=fold_sse, fold_residual=fold_residual))
    return fits


def fit_effects(channel: Channel, effects: list[Effect], folds: np.ndarray,
                fixed: dict | None = None, start: dict | None = None) -> Fit:
    """:func:`fit_many` for one set."""
    return fit_many(channel, [effects], folds, fixed, start)[0]


def block_ids(times: np.ndarray, block_s: float) -> np.ndarray:
    return np.floor((times - times.min()) / block_s).astype(np.int64)


def block_bootstrap_intervals(fit: Fit, effects: list[Effect], times: np.ndarray,
                              block_s: float, draws: int, rng: np.random.Generator
                              ) -> dict[str, dict[str, list[float]]]:
    """95% intervals from a linearised block bootstrap (resampled time blocks, one GN step).

    Integer parameters get the degenerate interval at their value (their fit is
    a discrete search; a one-step linearisation does not apply).
    """
    space = _Space(effects)
    theta = np.array([fit.values[n][p.name] for n, p in space.cont])
    blocks = block_ids(times, block_s)
    uniq = np.unique(blocks)
    rows_of = [np.flatnonzero(blocks == b) for b in uniq]
    samples = []
    for _ in range(draws if space.cont else 0):
        pick = np.concatenate([rows_of[i] for i in rng.integers(0, len(uniq), len(uniq))])
        a, b = fit.jacobian[pick], fit.residual[pick]
        try:
            delta = np.linalg.lstsq(a, b, rcond=None)[0]
        except np.linalg.LinAlgError:
            continue
        samples.append(np.clip(theta - delta, space.low, space.high))
    out: dict[str, dict[str, list[float]]] = {e.name: {} for e in effects}
    if samples:
        arr = np.array(samples)
        lo, hi = np.percentile(arr, [2.5, 97.5], axis=0)
        for (name, p), a, b in zip(space.cont, lo, hi, strict=True):
            out[name][p.name] = [float(a), float(b)]
    for name, p in space.ints:
        v = float(fit.values[name][p.name])
        out[name][p.name] = [v, v]
    return out


def null_gain_quantile(jacobian: np.ndarray, residual: np.ndarray, folds: np.ndarray,
                       joint: np.ndarray, draws: int, quantile: float,
                       rng: np.random.Generator) -> float:
    """Held-out gain a linear fit of ``jacobian`` reaches on baseline-like noise (quantile).

    Parametric bootstrap of the baseline: per joint, Gaussian AR(1) series with the
    residual's variance and lag-1 correlation, fitted on the training folds and
    scored on the held-out ones, as the finder does with real data.
    """
    if jacobian.shape[1] == 0:
        return 0.0
    k = int(folds.max()) + 1
    series = {}
    for j in np.unique(joint):
        rows = np.flatnonzero(joint == j)
        x = residual[rows]
        sd = float(np.std(x)) or 1e-12
        rho = float(np.clip(np.corrcoef(x[:-1], x[1:])[0, 1], -0.99, 0.99)) if x.size > 2 else 0.0
        series[j] = (rows, sd, 0.0 if not np.isfinite(rho) else rho)
    # All draws at once: one AR(1) filter per joint, one multi-right-hand-side least
    # squares per fold (the dynamics channel has 48 row groups and ~10^4 rows).
    e = np.zeros((draws, residual.size))
    for rows, sd, rho in series.values():
        w = rng.standard_normal((draws, rows.size)) * sd * np.sqrt(1 - rho ** 2)
        w[:, 0] = rng.standard_normal(draws) * sd  # start in the stationary distribution
        e[:, rows] = lfilter([1.0], [1.0, -rho], w, axis=1)
    # Normal equations per fold from the held-out blocks' sums (train = all - held).
    jtj, jte = jacobian.T @ jacobian, jacobian.T @ e.T  # (p, p), (p, draws)
    sse = np.zeros(draws)
    for i in range(k):
        held = np.flatnonzero(folds == i)
        jh, eh = jacobian[held], e[:, held]
        jtj_h, jte_h = jh.T @ jh, jh.T @ eh.T
        coef = np.linalg.lstsq(jtj - jtj_h, jte - jte_h, rcond=None)[0]  # (p, draws)
        sse += (np.sum(eh ** 2, axis=1) - 2 * np.sum(coef * jte_h, axis=0)
                + np.sum(coef * (jtj_h @ coef), axis=0))
    gains = 1.0 - sse / np.sum(e ** 2, axis=1)
    return float(np.quantile(gains, quantile))
