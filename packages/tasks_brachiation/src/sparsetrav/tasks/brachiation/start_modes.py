"""Brachiation start modes: where on the ladder an episode begins hanging.

Modes (``BrachiateConfig.start_modes`` maps each to a relative weight)
    ``bar0``: hanging by both hooks from the first bar (the variant's settled hang,
    :mod:`~sparsetrav.tasks.brachiation.hang_start`).
    ``mid_ladder``: hanging by both hooks from bar k, k drawn per reset uniformly
    among the variant's bars 1 .. n-3 whose settled hang succeeded, so at least one
    bar that the goal rule admits (goals stop at bar n-2) lies ahead. Each
    (variant, bar) start is placed like bar 0's, from the joint angles of the
    variant's settled bar-0 hang (the nominal pose has the soles 9 mm inside each
    other, which the bar-0 settle pushes apart), checked free of penetration, and
    settled like bar 0's, once at setup.
    ``straddle``: one hook seated on bar k, the other on bar k+1, k in 0 .. n-3,
    either hook leading, drawn per reset uniformly among the variant's settled
    straddles (:mod:`~sparsetrav.tasks.brachiation.straddle_start`); a variant
    without one (bars beyond the arms' reach) starts from the two-hook hang at
    bar 0 and counts as ``bar0``. The start bar is k, the trailing one.
Goal
    Drawn relative to the start bar k with the rule that holds from bar 0: uniform
    over bars ``k+1 .. k + last``, ``last = 1 + round(ℓ·(span − 1))`` with the
    curriculum (``span`` = the n-2-k bars ahead up to bar n-2), ``last = span``
    without; from k = 0 that is the bar-0 rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from sparsetrav.tasks.brachiation.hang_start import (
    HangReference,
    HangStarts,
    NominalPoseConfig,
    place_hang,
    settle_rows,
)
from sparsetrav.tasks.brachiation.placement_check import (
    PLACEMENT_TOLERANCE_M,
    min_contact_distance,
)

START_MODES = ("bar0", "mid_ladder", "straddle")
DEFAULT_START_MODES = {"bar0": 1.0, "mid_ladder": 0.0, "straddle": 0.0}


def check_start_modes(modes: dict[str, float], owner: str) -> None:
    """One clear error for a bad ``start_modes`` mapping (unknown mode, negative or
    non-finite weight, all weights zero)."""
    unknown = sorted(set(modes) - set(START_MODES))
    if unknown:
        raise ValueError(f"{owner}.start_modes: unknown mode(s) {unknown}; modes are "
                         f"{list(START_MODES)}")
    for mode, w in modes.items():
        if not (isinstance(w, (int, float)) and 0.0 <= w < float("inf")):
            raise ValueError(f"{owner}.start_modes.{mode}={w!r}: must be a finite weight >= 0")
    if not sum(modes.values()) > 0:
        raise ValueError(f"{owner}.start_modes={modes!r}: weights sum to 0; give some mode a "
                         "weight > 0 (e.g. bar0=1)")


def mode_probabilities(modes: dict[str, float]) -> torch.Tensor:
    """(len(START_MODES),) the weights normalized, in :data:`START_MODES` order."""
    w = torch.tensor([float(modes.get(m, 0.0)) for m in START_MODES], dtype=torch.float64)
    return w / w.sum()


@dataclass(frozen=True)
class BarStarts:
    """Settled hangs of every variant from every bar: qpos (K, B, nq); ok (K, B) bool, False
    where the bar is not a mid-ladder start bar (0, or beyond n-3) or its settle failed."""

    qpos: torch.Tensor
    ok: torch.Tensor


def settle_bar_starts(env, ladder, hang: HangStarts, ref: HangReference, nominal: torch.Tensor,
                      cfg: NominalPoseConfig) -> BarStarts:
    """Place and settle every variant hanging from each of its bars 1 .. n-3 (slot 0 holds
    the bar-0 hang ``hang``), all (variant, bar) pairs in parallel over the env rows; a
    pair whose placement penetrates (:mod:`~sparsetrav.tasks.brachiation.placement_check`)
    or whose settle fails is not ok. Uses the env rows as scratch, like the bar-0 settle."""
    n = env.num_envs
    k_count, b_count = ladder.radii.shape
    qpos = hang.qpos[:, None].repeat(1, b_count, 1)
    ok = torch.zeros(k_count, b_count, dtype=torch.bool)
    bars = torch.arange(b_count)[None].expand(k_count, -1)
    pairs = torch.nonzero((bars >= 1) & (bars <= (ladder.num_bars - 3)[:, None]))
    rows = torch.arange(n)
    q_index = torch.as_tensor(env.backend.layout.qpos_index(env.pipeline.joints.names))
    for start in range(0, len(pairs), n):
        chunk = pairs[start:start + n]
        pick = chunk[rows % len(chunk)]  # spare rows repeat pairs of the chunk
        variants, bar = pick[:, 0], pick[:, 1]
        ladder.assign(env, rows, variants)
        joints = hang.qpos[variants][:, q_index]
        place_hang(env, ladder, rows, variants, bar, ref, joints)
        first = rows[:len(chunk)]
        clear = min_contact_distance(env, first) >= -PLACEMENT_TOLERANCE_M
        settled, good = settle_rows(env, nominal.expand(n, -1).clone(), cfg)
        qpos[chunk[:, 0], chunk[:, 1]] = settled[first]
        ok[chunk[:, 0], chunk[:, 1]] = good[first] & clear
    return BarStarts(qpos=qpos, ok=ok)


def draw_modes(probs: torch.Tensor, n: int, gen: torch.Generator) -> torch.Tensor:
    """(n,) long indices into :data:`START_MODES`, drawn with probabilities ``probs``."""
    return torch.multinomial(probs.expand(n, -1), 1, replacement=True, generator=gen).squeeze(1)


def draw_start_bars(ok: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    """(n,) long: per row of ``ok`` (n, B) a bar drawn uniformly among its True entries
    (bar 0 where a row has none)."""
    weights = ok.double()
    none = ~ok.any(dim=1)
    weights[none, 0] = 1.0
    return torch.multinomial(weights, 1, generator=gen).squeeze(1)


def draw_straddles(ok: torch.Tensor, gen: torch.Generator
                   ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Per row of ``ok`` (n, B, 2) a (bar, leading side) drawn uniformly among its True
    entries: bar (n,), side (n,), and (n,) whether the row had any (else bar 0, side 0)."""
    flat = ok.flatten(1).double()
    has = ok.flatten(1).any(dim=1)
    flat[~has, 0] = 1.0
    pick = torch.multinomial(flat, 1, generator=gen).squeeze(1)
    return pick // 2, pick % 2, has


def draw_goal_bars(start: torch.Tensor, num_bars: torch.Tensor, levels: torch.Tensor | None,
                   u: torch.Tensor) -> torch.Tensor:
    """(n,) goal bars ahead of ``start`` (module docstring, "Goal"): ``levels`` (n,) the
    curriculum levels, None without the goal curriculum; ``u`` (n,) uniform draws in [0, 1)."""
    n_bars = num_bars.clamp(min=3)
    span = n_bars - 2 - start
    last = span if levels is None else 1 + torch.round(levels * (span - 1)).long()
    return start + 1 + (u * last).long().clamp(max=last - 1)
