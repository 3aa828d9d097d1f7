"""Name the cause: forward-stepwise selection of library effects by held-out gain.

Per step, every remaining effect is fitted jointly with the effects already
accepted on its channel, on training folds (contiguous time blocks), and
scored on the held-out blocks. The best one is accepted only if its held-out
gain over the current model beats the null threshold: the quantile of the
gain the same fit reaches on a parametric bootstrap of the baseline residual,
plus a penalty per parameter. Thresholds are library constants, not options.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sparsetrav.core.sysid.channels import Channel
from sparsetrav.core.sysid.effect import Effect
from sparsetrav.core.sysid.fit import (
    Fit,
    block_bootstrap_intervals,
    fit_many,
    folds_of,
    null_gain_quantile,
)
from sparsetrav.core.sysid.joint_effects import screened_joints
from sparsetrav.core.sysid.unexplained import structured

NUM_FOLDS = 4
NULL_DRAWS = 60
NULL_QUANTILE = 0.99
PARAM_PENALTY = 0.01  # held-out gain (fraction of MSE) each parameter must pay for
MIN_GAIN = 0.02  # floor on the accepted gain: below it a name is not worth giving
BOOTSTRAP_DRAWS = 200
BLOCK_S = 1.0
MAX_EFFECTS = 6
# Per-joint candidates (:mod:`.joint_effects`) are searched on the joints holding most of
# the channel's current residual: this many per channel and step.
TOP_JOINTS = {"actuator": 4, "dynamics": 2}
CONFIDENT_GAIN = 0.9  # a channel left structured keeps its names only above this total gain
MOVED_SHARE = 0.1  # a row counts as acted on when the fit changes its SSE by this share
# A name needs held-out gain in this many of the NUM_FOLDS time blocks: a gain from one
# block is a local replay misfit (an independent null log's single load spike below the
# battery floor named a -15 V floor shift on one block's 3 %).
MIN_FOLDS_IMPROVED = 2
FOLD_SHARE = 0.01  # a block counts as improved when its held-out SSE drops by this share


@dataclass
class Accepted:
    """An accepted effect: values, 95% intervals, held-out gain on its channel (fraction)."""

    effect: Effect
    values: dict[str, float]
    intervals: dict[str, list[float]]
    heldout_gain: dict[str, float]
    threshold: float
    asymptotic: dict[str, float] = field(default_factory=dict)  # 95% half-widths, Jacobian


@dataclass
class Candidate:
    """One step's evaluation of one effect (for the report's ranking table)."""

    step: int
    name: str
    channel: str
    gain: float
    threshold: float


@dataclass
class ChannelState:
    """Search state of one channel.

    ``fixed``: values of effects accepted on the channels it depends on
    (``Channel.depends_on``), applied in every replay of this one; ``start_residual``
    is its residual with them (the baseline's when there are none), which its own
    effects' gains are measured against.
    """

    channel: Channel
    folds: np.ndarray
    effects: list[Effect] = field(default_factory=list)
    fit: Fit | None = None
    baseline_residual: np.ndarray | None = None
    baseline_heldout_sse: float = 0.0
    fixed: dict = field(default_factory=dict)
    start_residual: np.ndarray | None = None

    @property
    def start_sse(self) -> float:
        return float(np.sum(self.start_residual ** 2))

    @property
    def heldout_sse(self) -> float:
        return float(self.fit.fold_sse.sum()) if self.fit is not None else self.start_sse

    @property
    def residual(self) -> np.ndarray:
        return self.fit.residual if self.fit is not None else self.start_residual

    @property
    def extended_residual(self) -> np.ndarray:
        """Held-out residual of the extended model (what ``extended_rmse`` reports)."""
        return self.fit.fold_residual if self.fit is not None else self.start_residual


@dataclass
class FinderResult:
    """Attributes: accepted effects; every candidate evaluation; per-channel state;
    ``withdrawn``: names accepted then withdrawn because their channel stayed structured
    (an effect outside the library: the closest name would be a wrong one)."""

    accepted: list[Accepted]
    candidates: list[Candidate]
    states: dict[str, ChannelState]
    withdrawn: list[Accepted] = field(default_factory=list)


def find_effects(channels: dict[str, Channel], library: dict[str, Effect],
                 seed: int = 0) -> FinderResult:
    """Run the stepwise search over the effects of ``library`` whose channel is present.

    Channels that depend on others (the dynamics channel replays the actuation
    pipeline, so an actuator effect changes its trajectories; the drives' ν comes from
    the battery's V_nom) are searched after those are settled and their names checked,
    with their accepted values fixed. A channel whose input comes from later ones
    (``load_from``: the battery load is the drives' torque) is searched again with
    their names fixed when that input fits it better than the baseline's; its
    second names replace its first.
    """
    rng = np.random.default_rng(seed)
    states: dict[str, ChannelState] = {}
    for name, ch in channels.items():
        base = ch.residuals([{}])[0]
        st = ChannelState(channel=ch, folds=folds_of(ch.times, NUM_FOLDS), baseline_residual=base,
                          start_residual=base)
        st.baseline_heldout_sse = float(np.sum(base ** 2))
        states[name] = st
    stages, left = [], list(channels)
    while left:  # a channel after those it depends on (that the log feeds)
        ready = [n for n in left if not set(getattr(channels[n], "depends_on", ())) & set(left)]
        stages.append(ready or left)
        left = [n for n in left if n not in stages[-1]]
    accepted: list[Accepted] = []
    candidates: list[Candidate] = []
    withdrawn: list[Accepted] = []
    for stage in stages:
        for name in stage:
            st = states[name]
            st.fixed = {a.effect.name: dict(a.values) for a in accepted
                        if a.effect.channel in getattr(st.channel, "depends_on", ())}
            if st.fixed:
                st.start_residual = st.channel.residuals([st.fixed])[0]
        pool = [e for e in library.values() if e.channel in stage]
        _search({n: states[n] for n in stage}, pool, accepted, candidates, rng)
        for name in stage:
            gone = _withdraw(states[name], accepted)
            withdrawn += gone
            accepted = [a for a in accepted if a not in gone]
    for name, st in states.items():  # inputs that come from later stages: search again
        feed = {a.effect.name: dict(a.values) for a in accepted
                if a.effect.channel in getattr(st.channel, "load_from", ())}
        fixed = {**{a.effect.name: dict(a.values) for a in accepted
                    if a.effect.channel in getattr(st.channel, "depends_on", ())}, **feed}
        start = st.channel.residuals([fixed])[0] if feed else None
        # Only when the fed input fits better (a 30 ms latency's load: 0.32 -> 0.076 V);
        # a synthetic delay's start transient made the battery replay worse, not better.
        if start is None or float(np.sum(start ** 2)) >= float(np.sum(st.baseline_residual ** 2)):
            continue
        accepted = [a for a in accepted if a.effect.channel != name]
        st.effects, st.fit, st.fixed, st.start_residual = [], None, fixed, start
        _search({name: st}, [e for e in library.values() if e.channel == name], accepted,
                candidates, rng)
        gone = _withdraw(st, accepted)
        withdrawn += gone
        accepted = [a for a in accepted if a not in gone]
    for st in states.values():  # intervals of the final joint fits
        if st.fit is None:
            continue
        iv = block_bootstrap_intervals(st.fit, st.effects, st.channel.times, BLOCK_S,
                                       BOOTSTRAP_DRAWS, rng)
        half = _asymptotic(st)
        for acc in accepted:
            if acc.effect.channel == st.channel.name:
                acc.values = st.fit.values[acc.effect.name]
                acc.intervals = iv[acc.effect.name]
                acc.asymptotic = half.get(acc.effect.name, {})
    return FinderResult(accepted=accepted, candidates=candidates, states=states,
                        withdrawn=withdrawn)


def _search(states: dict[str, ChannelState], pool: list[Effect], accepted: list[Accepted],
            candidates: list[Candidate], rng: np.random.Generator) -> None:
    """Forward-stepwise acceptance over ``pool`` (in place: ``accepted``, ``candidates``)."""
    pool = list(pool)
    step = len({c.step for c in candidates})
    while len(accepted) < MAX_EFFECTS and pool:
        best = None
        by_channel: dict[str, list[Effect]] = {}
        screened = {c: _screen(st) for c, st in states.items()}
        for effect in pool:
            j = effect.extra.get("joint_index")
            if j is None or j in screened[effect.channel]:
                by_channel.setdefault(effect.channel, []).append(effect)
        for chan, effects in by_channel.items():
            st = states[chan]
            start = st.fit.values if st.fit is not None else None
            sets = [[*st.effects, e] for e in effects]
            if st.effects:  # the accepted effects alone, fitted on from where they stand
                sets.append(list(st.effects))
            fits = fit_many(st.channel, sets, st.folds, fixed=st.fixed, start=start)
            if st.effects:
                # A candidate's joint fit also takes the accepted effects further; those
                # steps are not its gain. Measured against the accepted effects' own
                # further fit (a mounting fit still converging credited 0.02-0.035 to a
                # range noise it never had), which becomes the current fit if better.
                again = fits.pop()
                if float(again.fold_sse.sum()) < st.heldout_sse:
                    st.fit = again
            for effect, fit in zip(effects, fits, strict=True):
                gain = 1.0 - float(fit.fold_sse.sum()) / max(st.heldout_sse, 1e-300)
                nparams = len(effect.params)
                ncont = sum(not p.integer for p in effect.params)
                jac = fit.jacobian[:, fit.jacobian.shape[1] - ncont:]
                jac = np.hstack([jac, _integer_columns(st, effect, fit)])
                null = null_gain_quantile(jac, st.residual, st.folds, st.channel.joint,
                                          NULL_DRAWS, NULL_QUANTILE, rng)
                threshold = max(null, 0.0) + PARAM_PENALTY * nparams + MIN_GAIN
                candidates.append(Candidate(step, effect.name, effect.channel, gain, threshold))
                # Rank by penalised held-out gain; accept above the null threshold and only
                # when the fitted change is large enough to be more than replay error.
                score = gain - PARAM_PENALTY * nparams
                now = _fold_sse(st)
                better = int(np.sum(fit.fold_sse < (1.0 - FOLD_SHARE) * now))
                ok = (gain > threshold and effect.relevant(fit.values[effect.name])
                      and better >= MIN_FOLDS_IMPROVED)
                if ok and (best is None or score > best[0]):
                    best = (score, effect, fit, gain, threshold)
        step += 1
        if best is None:
            return
        _, effect, fit, gain, threshold = best
        st = states[effect.channel]
        st.effects.append(effect)
        st.fit = fit
        pool.remove(effect)
        accepted.append(Accepted(effect, fit.values[effect.name], {}, {effect.channel: gain},
                                 threshold))


def _fold_sse(st: ChannelState) -> np.ndarray:
    """(K,) held-out SSE per fold of the current model (the start residual's without one)."""
    if st.fit is not None:
        return st.fit.fold_sse
    k = int(st.folds.max()) + 1
    return np.bincount(st.folds, weights=st.start_residual ** 2, minlength=k)


def _screen(st: ChannelState) -> set[int]:
    """Joint indices whose per-joint candidates are searched this step (:data:`TOP_JOINTS`)."""
    log = getattr(st.channel, "log", None)
    top = TOP_JOINTS.get(st.channel.name, 0)
    if log is None or not top or log.q.ndim != 2 or not log.q.shape[1]:
        return set()
    return screened_joints(st.residual, st.channel.joint, log.q.shape[1], top)


def _integer_columns(st: ChannelState, effect: Effect, fit: Fit) -> np.ndarray:
    """(R, 2k) residual changes along each integer parameter of ``effect``, for the null
    threshold: one step from its fit, and the whole move from its neutral to the fit.

    Without them an integer effect's null was 0 (a search over 31 floor voltages found
    9 % of a null log's battery misfit at a threshold of 0.03). The one-step column alone
    is zero where the residual is flat around the fit (a floor lowered out of reach: an
    independent null log's one load spike below the floor named a -15 V shift at a null
    of 0); the move is the direction the exhaustive search actually went.
    """
    cols = []
    for p in effect.params:
        if not p.integer:
            continue
        values = {k: dict(v) for k, v in fit.values.items()}
        v = values[effect.name][p.name]
        values[effect.name][p.name] = v + 1 if v + 1 <= p.high else v - 1
        cols.append(st.channel.residuals([{**st.fixed, **values}])[0] - fit.residual)
        if v != p.neutral:
            values[effect.name][p.name] = p.neutral
            cols.append(fit.residual - st.channel.residuals([{**st.fixed, **values}])[0])
    cols = [c for c in cols if np.any(c)]
    return np.stack(cols, axis=1) if cols else np.zeros((fit.residual.size, 0))


def _withdraw(st: ChannelState, accepted: list[Accepted]) -> list[Accepted]:
    """The names of ``st``'s channel when it stays structured below CONFIDENT_GAIN (reset)."""
    if st.fit is None:
        return []
    total = 1.0 - st.heldout_sse / max(st.start_sse, 1e-300)
    rows = _moved_rows(st)
    log = getattr(st.channel, "log", None)
    names = getattr(st.channel, "row_names", None) or (log.joint_names if log else None)
    if total < CONFIDENT_GAIN and structured(for_structure(st.channel, st.fit.residual)[rows],
                                             st.channel.joint[rows], st.channel.name, names):
        st.effects, st.fit = [], None
        return [a for a in accepted if a.effect.channel == st.channel.name]
    return []


def for_structure(channel: Channel, residual: np.ndarray) -> np.ndarray:
    """The residual the structure tests see: the channel's ``structure_residual`` of it
    where it has one (dynamics: replay noise of the start state removed)."""
    hook = getattr(channel, "structure_residual", None)
    return hook(residual) if hook is not None else residual


def _moved_rows(st: ChannelState) -> np.ndarray:
    """Rows whose structure counts against the channel's names: those the accepted
    effects act on, i.e. whose sum of squares the fit changed by MOVED_SHARE or more.

    Structure in a row they leave as it was (the edge statistics under a range bias,
    the waist yaw under a zero offset, a joint the baseline misfits anyway) is
    reported as unexplained but is no sign that the names are wrong; structure left
    in a row they acted on is (an out-of-library effect's closest name). Rows are
    joints (actuator, battery), q and q̇ per joint (dynamics) or statistics (lidar).
    """
    joint = st.channel.joint
    start = np.bincount(joint - joint.min(), weights=st.start_residual ** 2)
    now = np.bincount(joint - joint.min(), weights=st.fit.residual ** 2)
    # Lowered or raised: a row the fit made worse is one it acts on too (a scalar
    # torque scale fitted to one knee's error moved the hips the other way).
    acted = np.abs(now - start) >= MOVED_SHARE * start
    return acted[joint - joint.min()]


def _asymptotic(st: ChannelState) -> dict[str, dict[str, float]]:
    """mujoco.sysid's Jacobian intervals (i.i.d. residuals assumed; the block bootstrap is
    what the summary reports, as the residuals are autocorrelated)."""
    import mujoco.sysid

    jac = st.fit.jacobian
    if jac.shape[1] == 0:
        return {}
    _, half = mujoco.sysid.calculate_intervals([st.fit.residual], jac)
    names = [(e.name, p.name) for e in st.effects for p in e.params if not p.integer]
    out: dict[str, dict[str, float]] = {}
    for (effect, param), h in zip(names, np.atleast_1d(half), strict=True):
        out.setdefault(effect, {})[param] = float(h)
    return out
