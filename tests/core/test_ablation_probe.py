"""The centerline probe and the ablation table, against closed-form cases."""

from __future__ import annotations

import torch

from sparsetrav.core.learn.ablation.probe import ProbeData, fit_linear_probe
from sparsetrav.core.learn.ablation.runner import markdown_table


def mse(pred, target):
    return (pred - target).square().mean()


def test_probe_recovers_a_linear_code_and_not_noise():
    g = torch.Generator().manual_seed(0)
    latent = torch.randn(100, 8, 16, generator=g)
    w = torch.randn(16, 6, generator=g)
    target = latent @ w + 0.5
    # A state that linearly holds the target: held-out loss ~ 0.
    assert fit_linear_probe(latent, target, mse) < 1e-4
    # A state unrelated to the target: the best a linear map can do is the mean, whose
    # loss is the target variance (~ |w_col|^2 per output, here ~16), up to sampling noise.
    noise = torch.randn(100, 8, 16, generator=g)
    var = float(target.var(dim=(0, 1)).mean())
    loss = fit_linear_probe(noise, target, mse)
    assert 0.9 * var < loss < 1.2 * var


def test_bc_loss_per_phase_averages_the_right_steps():
    sq = torch.tensor([[1.0, 3.0], [5.0, 7.0]])
    phase = torch.tensor([[0, 1], [1, 1]])
    data = ProbeData(sq, phase, torch.zeros(2, 2, 4), None, None, ("up", "brach", "down"))
    bc = data.bc_loss()
    assert bc["total"] == 4.0 and bc["up"] == 1.0 and bc["brach"] == 5.0
    assert bc["down"] != bc["down"]  # never visited: NaN, shown as a dash


def test_table_marks_the_best_and_scales_by_100():
    rows = [{"label": "A", "encoder_params": 13824, "bc": {"total": 0.0235, "up": 0.02},
             "centerline_probe": 0.0071, "centerline_head": 0.005},
            {"label": "Blind", "encoder_params": 0, "bc": {"total": 0.029, "up": 0.03},
             "centerline_probe": 0.0207, "centerline_head": None}]
    md = markdown_table({"task": "traverse", "env_steps_per_student": 1000, "seed": 0,
                         "eval_steps": 10, "eval_seed": 1, "variants": rows})
    assert "| A | 13.8k | **2.35** | **2.00** | **0.71** | 0.50 |" in md
    assert "| Blind | – | 2.90 | 3.00 | 2.07 | – |" in md
