"""Hide a lidar effect in a synthetic log with lidar frames; the finder, blind, must name it.

The default run searches the lidar channel alone (``find_effects`` on it: ~3-8 s a
log on the shared machine), for two seeds and a null log; the ``benchmark`` sweep
runs every lidar effect over three seeds and 20 null logs through ``analyze_log``
(every channel the log feeds, as ``sparsetrav sysid`` does). Logs come through the
lidar effects' ``extra`` hooks: core tests do not import perception.
"""

from __future__ import annotations

import numpy as np
import pytest

from sparsetrav.core.logs import read_log
from sparsetrav.core.sysid.analyze import analyze_log
from sparsetrav.core.sysid.finder import find_effects
from sparsetrav.core.sysid.hidden import parameters_off_truth
from sparsetrav.core.sysid.library import load_library
from sparsetrav.core.sysid.synth import SynthConfig

LIBRARY = load_library()
LIDAR = tuple(n for n, e in LIBRARY.items() if e.channel == "lidar" and "synthesize" in e.extra)
pytestmark = pytest.mark.skipif(not LIDAR, reason="no lidar effects registered (perception)")
LOG_S = 10.0


def _hooks():
    extra = LIBRARY[LIDAR[0]].extra
    return extra["draw"], extra["synthesize"], extra["channel"]


def _draw(name: str, seed: int) -> dict:
    return {name: _hooks()[0](name, np.random.default_rng(3000 + seed))}


def _log(tmp_path, truth: dict, seed: int):
    path = tmp_path / f"lidar_{seed}"
    _hooks()[1](path, truth, seed=seed, cfg=SynthConfig(duration_s=LOG_S))
    return path


def _lidar_search(path):
    """(channel, FinderResult) of the lidar channel alone."""
    channel, note = _hooks()[2](read_log(path), LIBRARY)
    assert channel is not None, note
    return channel, find_effects({"lidar": channel}, LIBRARY)


def _gain(channel, values: dict) -> float:
    base, res = channel.residuals([{}, values])
    return 1.0 - float(np.sum(res ** 2) / np.sum(base ** 2))


def _check_named(name: str, truth: dict, accepted: list, gain: float, oracle: float):
    """The hidden effect is the only name (as in the joint-state sweep), with its values."""
    names = [a.effect.name for a in accepted]
    # One line per log for the sweep's record (shown with -s or on failure).
    print(f"hidden {truth}; named {[(a.effect.name, a.values) for a in accepted]}; "
          f"gain {gain:.3f}, oracle {oracle:.3f}")
    assert names == [name], f"found {names}, hidden {name}"
    first = accepted[0]
    bad = parameters_off_truth(LIBRARY[name], first.values, first.intervals, truth[name])
    assert not bad, bad
    assert gain >= 0.5 * oracle, f"held-out gain {gain:.3f} < half the oracle's {oracle:.3f}"


# Default run: a curved one-parameter fit (noise added in quadrature) and the
# two-parameter edge effect; the sweep below covers all seven.
@pytest.mark.parametrize(("name", "seed"), [("lidar_range_noise", 0), ("lidar_edge_bleed", 1)])
def test_hidden_lidar_effect_is_named(tmp_path, name, seed):
    truth = _draw(name, seed)
    channel, result = _lidar_search(_log(tmp_path, truth, seed))
    oracle = _gain(channel, truth)
    assert oracle > 0.2  # a detectable draw
    st = result.states["lidar"]
    _check_named(name, truth, result.accepted, 1.0 - st.heldout_sse / st.start_sse, oracle)


def test_lidar_latency_replay_is_least_at_the_hidden_delay(tmp_path):
    """Frames taken 0.12 s before their stamps by the walking sensor: the replay from the
    poses delay_s earlier (footprint grid nodes of 0.02 s, interpolated between) fits best
    at the hidden delay, and a fixed mounting rotation cannot stand for it."""
    channel, _ = _hooks()[2](read_log(_log(tmp_path, {"lidar_latency": {"delay_s": 0.12}}, 4)),
                             LIBRARY)
    delays = [0.0, 0.08, 0.12, 0.16]
    res = channel.residuals([{"lidar_latency": {"delay_s": d}} for d in delays])
    sse = np.sum(res ** 2, axis=1)
    assert delays[int(np.argmin(sse))] == 0.12, dict(zip(delays, sse.round(1), strict=True))
    assert sse[2] < 0.2 * sse[0]
    # The lag's per-frame rotation follows the angular velocity (mean ~0 over the walk's
    # periods): the best fixed rotation of a few explains little of it.
    mounts = [{"lidar_mount_miscalibration": {"roll": 0.0, "pitch": p, "yaw": y}}
              for p in (-0.01, 0.0, 0.01) for y in (-0.01, 0.0, 0.01)]
    assert np.sum(channel.residuals(mounts) ** 2, axis=1).min() > 0.5 * sse[0]


def test_lidar_null_log_no_effect(tmp_path):
    """No hidden effect, nuisances and the truth's 16-ray footprint on: no lidar name."""
    channel, result = _lidar_search(_log(tmp_path, {}, 31))
    assert result.accepted == [] and result.withdrawn == []
    # The replay casts the footprint: on a null log the count kinds it moves are centred
    # (mean baseline residual over 80 frames, in noise floors: SE ~0.11; measured <= 0.11
    # on seeds 31 and 32), where the simulator's single dithered ray is off by over a floor
    # (edge_dropout +1.18, edge_mixed -1.17; docs/sysid.md "The beam footprint").
    kinds = list(channel.row_names)
    base = channel.residuals([{}])[0]
    mean = {k: float(base[channel.joint == kinds.index(k)].mean())
            for k in ("dropout", "edge_dropout", "edge_mixed")}
    assert all(abs(m) < 0.4 for m in mean.values()), mean
    single, frozen = channel.predict(channel.base, footprint=False)
    res = channel.residuals_of(single, frozen)
    gap = {k: float(res[channel.joint == kinds.index(k)].mean())
           for k in ("edge_dropout", "edge_mixed")}
    assert gap["edge_dropout"] > 0.8 and gap["edge_mixed"] < -0.8, gap
    # Continuous at the baseline mounting (finite differences start there): a 1e-7 rad
    # rotation moves the prediction by the single ray's change only, ~0 here.
    tiny = channel.residuals([{"lidar_mount_miscalibration":
                               {"roll": 1e-7, "pitch": 0.0, "yaw": 0.0}}])[0]
    assert np.abs(tiny - base).max() < 1e-3


@pytest.mark.benchmark
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name", LIDAR)
def test_hidden_lidar_sweep(tmp_path, name, seed):
    """Blind, every channel: the only name over all channels is the hidden lidar effect."""
    truth = _draw(name, 10 + seed)
    analysis = analyze_log(_log(tmp_path, truth, 10 + seed))
    st = analysis.result.states["lidar"]
    oracle = _gain(analysis.channels["lidar"], truth)
    _check_named(name, truth, analysis.result.accepted, 1.0 - st.heldout_sse / st.start_sse,
                 oracle)


@pytest.mark.benchmark
def test_lidar_null_sweep(tmp_path):
    names = [[e["name"] for e in analyze_log(_log(tmp_path, {}, 200 + s)).summary["effects"]]
             for s in range(20)]
    print(f"null sweep: {sum(n == [] for n in names)}/20 no effect; named {names}")
    assert sum(n == [] for n in names) >= 19, names
