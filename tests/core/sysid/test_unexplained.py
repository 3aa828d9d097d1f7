"""The "unexplained" flag's null thresholds and the withdrawal rule's rows."""

from __future__ import annotations

import json

import numpy as np

from sparsetrav.core.sysid import unexplained
from sparsetrav.core.sysid.finder import ChannelState, _moved_rows
from sparsetrav.core.sysid.fit import Fit


def test_thresholds_come_from_the_null_table():
    table = json.loads(unexplained.TABLE.read_text())
    assert table["false_flag"] == 0.05 and table["logs"] >= 10
    for channel, rows in table["thresholds"].items():
        for row, value in rows.items():
            assert unexplained.threshold(channel, row) == max(unexplained.RATIO, value)
    assert unexplained.threshold("actuator", "no_such_joint") == unexplained.RATIO
    assert unexplained.threshold(None, None) == unexplained.RATIO


def _slow(rng, n=500, amp=1.0):
    t = np.arange(n) * 0.02
    return amp * np.sin(2 * np.pi * 0.3 * t) + 0.1 * rng.standard_normal(n), t


def test_a_row_is_flagged_above_its_own_threshold_only():
    rng = np.random.default_rng(0)
    slow, t = _slow(rng)
    x = slow * 0.08  # ratio ~ 6: above 2, below nothing else
    ratio = unexplained.ratio(x)
    assert 4 < ratio < 10
    battery = unexplained.threshold("battery", "battery")
    flags = unexplained.find_unexplained("battery", x, t, np.full(t.size, -1), ())
    assert bool(flags) == (ratio >= battery)
    flags = unexplained.find_unexplained("actuator", x, t, np.zeros(t.size, int), ("J00",))
    assert flags and flags[0]["where"]["joints"] == ["J00"]
    noise = 0.1 * rng.standard_normal(t.size)
    assert unexplained.find_unexplained("actuator", noise, t, np.zeros(t.size, int),
                                        ("J00",)) == []


class _Chan:
    name = "actuator"

    def __init__(self, joint):
        self.joint = joint


def test_withdrawal_counts_only_rows_the_effects_acted_on():
    rng = np.random.default_rng(1)
    slow, t = _slow(rng)
    joint = np.repeat([0, 1], t.size)
    start = np.concatenate([slow, slow])
    now = np.concatenate([0.1 * rng.standard_normal(t.size), slow])  # row 1 untouched
    joint, start, now = (np.concatenate([joint, np.full(t.size, 2)]),
                         np.concatenate([start, slow]), np.concatenate([now, 1.5 * slow]))
    st = ChannelState(channel=_Chan(joint), folds=np.zeros(joint.size, int),
                      start_residual=start,
                      fit=Fit(values={}, residual=now, jacobian=np.zeros((joint.size, 1)),
                              fold_sse=np.zeros(1), fold_residual=now))
    rows = _moved_rows(st)
    assert rows[joint == 0].all() and not rows[joint == 1].any()
    assert rows[joint == 2].all()  # made worse: acted on too
