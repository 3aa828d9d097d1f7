"""Per-phase success of the sim2sim suite on scripted traces (no simulator)."""

import pytest
import torch

from sparsetrav.tasks.brachiation.scoring import TraverseScorer
from sparsetrav.tasks.ducking.scoring import DuckingScorer

DT = 0.02  # 50 Hz: 0.5 s = 25 steps
UP, BRACH, DOWN = 0, 1, 2


def _run(script, dt=DT):
    """``script``: list of per-env lists of (phase, hanging, landed, active) per step."""
    n, t_max = len(script), max(len(s) for s in script)
    scorer = TraverseScorer(n, dt)
    for t in range(t_max):
        rows = [s[t] if t < len(s) else (s[-1][0], False, False, False) for s in script]
        phase, hanging, landed, active = (torch.tensor(c) for c in zip(*rows, strict=True))
        scorer.update(phase.long(), hanging.bool(), landed.bool(), active.bool())
    return scorer.outcome()


def seq(phase, hanging, landed, steps, active=True):
    return [(phase, hanging, landed, active)] * steps


FULL = (seq(UP, False, False, 20) + seq(UP, True, False, 5) + seq(BRACH, True, False, 40)
        + seq(DOWN, False, False, 30) + seq(DOWN, False, True, 26))


def test_full_sequence_in_order_succeeds_every_phase():
    out = _run([FULL])
    assert out.up.item() and out.brach.item() and out.down.item() and out.full.item()
    assert 0 <= out.up_step.item() < out.brach_step.item() < out.down_step.item()
    assert out.rates()["full"] == 100.0


def test_short_or_broken_hangs_are_not_up():
    short = seq(UP, True, False, 24) + seq(UP, False, False, 10)          # 0.48 s
    broken = seq(UP, True, False, 15) + seq(UP, False, False, 1) + seq(UP, True, False, 15)
    out = _run([short, broken])
    assert not out.up.any() and not out.full.any()


def test_trigger_without_up_and_landing_without_trigger_do_not_count():
    # 0.2 s of hanging is enough for the phase detector (0.1 s) but not for Up (0.5 s).
    no_up = seq(UP, True, False, 10) + seq(BRACH, True, False, 5) + seq(DOWN, False, True, 40)
    # Landed (standing upright) but the trigger never came: still in brachiate.
    no_trigger = seq(UP, True, False, 30) + seq(BRACH, False, True, 60)
    out = _run([no_up, no_trigger])
    assert out.brach.tolist() == [False, False] and out.down.tolist() == [False, False]
    assert out.up.tolist() == [False, True]


def test_landing_must_be_held_and_inactive_steps_are_ignored():
    short_land = seq(UP, True, False, 30) + seq(DOWN, False, True, 24) + seq(DOWN, False, False, 5)
    # The first episode ended (active False) before the landing: what the auto-reset
    # episode does afterwards must not count.
    ended = seq(UP, True, False, 30) + seq(DOWN, False, False, 3) + seq(DOWN, False, True, 40,
                                                                         active=False)
    out = _run([short_land, ended])
    assert out.brach.all() and not out.down.any()
    assert out.steps.tolist() == [59, 33]


def test_rates_are_conditional_like_the_paper_table():
    up_only = seq(UP, True, False, 30) + seq(BRACH, True, False, 10)
    nothing = seq(UP, False, False, 40)
    out = _run([FULL, FULL, up_only, nothing])
    r = out.rates()
    assert r["up"] == 75.0 and r["full"] == 50.0
    assert r["brach"] == pytest.approx(200 / 3)  # 2 of the 3 trials that got up
    assert r["down"] == 100.0  # both trials that brachiated landed
    assert r["counts"] == {"trials": 4, "up": 3, "brach": 2, "down": 2, "full": 2}
    assert _run([nothing]).rates()["brach"] is None  # no trial reached the phase


def test_ducking_success_needs_reach_without_touch():
    s = DuckingScorer(3)
    t = torch.tensor([True] * 3)
    s.update(torch.tensor([True, True, False]), torch.tensor([False, True, False]), t)
    # Env 2's episode ended; its auto-reset episode "reaches" but must not count.
    s.update(torch.tensor([True, True, True]), torch.tensor([False, True, False]),
             torch.tensor([True, True, False]))
    assert s.success().tolist() == [True, False, False]
    summary = s.summary()
    assert summary["success"] == pytest.approx(100 / 3)
    assert summary["counts"] == {"trials": 3, "success": 1, "reached": 2, "touched": 1}
