"""Fixtures of the sysid tests: synthetic logs in tmp_path."""

from __future__ import annotations

import pytest

from sparsetrav.core.plugins import get_registry
from sparsetrav.core.sysid.synth import SynthConfig, synthesize

LOG_S = 10.0  # short logs keep the default run fast (the finder needs >= 8 s)


@pytest.fixture
def make_log(tmp_path):
    def make(effects, seed, duration=LOG_S, truth_hook=None):
        path = tmp_path / f"log_{seed}_{len(list(tmp_path.iterdir()))}"
        synthesize(path, effects, seed=seed, cfg=SynthConfig(duration_s=duration),
                   registry=get_registry(), truth_hook=truth_hook)
        return path
    return make


@pytest.fixture
def indep_log(tmp_path):
    """``make(hidden, seed, duration=LOG_S, lidar=False, **kw)``: a log of the independent
    generator (``indepgen``: no finder code) in tmp_path."""
    import sys
    from pathlib import Path

    here = str(Path(__file__).parent)
    if here not in sys.path:
        sys.path.insert(0, here)
    from indepgen.cone_lidar import ConeLidar
    from indepgen.generate import generate

    def make(hidden=None, seed=0, duration=LOG_S, lidar=False, **kw):
        path = tmp_path / f"indep_{seed}_{len(list(tmp_path.iterdir()))}"
        return generate(path, hidden, seed=seed, duration_s=duration,
                        lidar=ConeLidar() if lidar else None, **kw)
    return make
