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
