"""Held-out evaluation of a distilled student: BC loss per phase and the centerline probe.

The rollout is DAgger-like, as in stage i: the student acts (its mean action),
the phase's teacher labels every step, and the env runs on the student's
actions from a fresh env seeded with the evaluation seed, so every student of
an ablation is judged on episodes drawn the same way.

Centerline probe (paper, table "Perception-encoder and auxiliary-loss
ablation"): how much of the nearest bar's pose a student's recurrent state
holds. A ridge-regularized linear map from the GRU output to the 6-D
centerline target is fit on the steps of half of the envs and scored with the
training loss's own metric (``cfg.aux_loss``: position MSE + sign-free
direction MSE) on the other half. Splitting by env keeps correlated steps of
one trajectory on one side. Linear, closed form: no optimizer settings to tune
per student, so the numbers compare encoders, not probe training.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from rsl_rl.utils import resolve_callable

from sparsetrav.core.env.factory import make_env


@dataclass
class ProbeData:
    """What one evaluation rollout recorded (T steps, N envs, P phases).

    Attributes:
        sq_err: (T, N) per-step mean squared action error, student vs active teacher.
        phase: (T, N) long phase ids.
        latent: (T, N, H) the student's GRU output at each step.
        target: (T, N, 6) centerline target, or None when the task has no aux group.
        head: (T, N, 6) the student's own centerline head output (None without a target).
        phase_names: the P phase names.
    """

    sq_err: torch.Tensor
    phase: torch.Tensor
    latent: torch.Tensor
    target: torch.Tensor | None
    head: torch.Tensor | None
    phase_names: tuple[str, ...]

    def bc_loss(self) -> dict[str, float]:
        """Mean squared action error overall (``total``) and per phase (NaN if unvisited)."""
        out = {"total": float(self.sq_err.mean())}
        for p, name in enumerate(self.phase_names):
            mask = self.phase == p
            out[name] = float(self.sq_err[mask].mean()) if mask.any() else float("nan")
        return out


def collect_probe_data(run, steps: int, seed: int) -> ProbeData:
    """Roll the finished :class:`~sparsetrav.core.learn.distill.runner.DistillRun`'s
    student for ``steps`` control steps in a fresh env seeded ``seed``."""
    cfg = run.cfg
    overrides = ([f"task.{o}" for o in cfg.task_overrides] + ["task.lidar=true"]
                 + [f"env.{o}" for o in cfg.env_overrides] + [f"env.seed={seed}"])
    env = make_env(cfg.task, cfg.num_envs, overrides)
    student, teacher = run.student, run.teacher
    student.eval()
    student.reset()
    obs = env.get_observations()
    sq_err, phases, latents, targets, heads = [], [], [], [], []
    with torch.inference_mode():
        for _ in range(steps):
            action = student(obs)
            label = teacher(obs)
            sq_err.append((action - label).square().mean(dim=1))
            phases.append(obs["phase"].reshape(-1).long())
            latents.append(student.last_latent.clone())
            if "aux" in obs:
                targets.append(obs["aux"].clone())
                heads.append(student.predict_centerline())
            obs, _, dones, _ = env.step(action)
            student.reset(dones)
    stack = torch.stack
    return ProbeData(stack(sq_err), stack(phases), stack(latents),
                     stack(targets) if targets else None, stack(heads) if heads else None,
                     tuple(run.phases))


def fit_linear_probe(latent: torch.Tensor, target: torch.Tensor, loss_fn,
                     ridge: float = 1e-3) -> float:
    """Held-out loss of a ridge linear decoder ``latent -> target``.

    ``latent`` (T, N, H), ``target`` (T, N, D): fit on envs [0, N/2), score on the
    rest with ``loss_fn(pred, target)``. ``ridge`` is relative to the mean
    eigenvalue of the (standardized) Gram matrix.
    """
    n = latent.shape[1]
    if n < 2:
        raise ValueError(f"the centerline probe splits envs in two halves; got {n} env(s): "
                         "evaluate with num_envs >= 2")
    half = n // 2
    x = latent.double()
    mean = x[:, :half].reshape(-1, x.shape[-1]).mean(0)
    std = x[:, :half].reshape(-1, x.shape[-1]).std(0).clamp_min(1e-6)
    x = (x - mean) / std
    x = torch.cat([x, torch.ones(*x.shape[:-1], 1, dtype=x.dtype)], dim=-1)
    y = target.double()
    xtr, ytr = x[:, :half].reshape(-1, x.shape[-1]), y[:, :half].reshape(-1, y.shape[-1])
    gram = xtr.T @ xtr
    lam = ridge * torch.trace(gram) / gram.shape[0]
    w = torch.linalg.solve(gram + lam * torch.eye(gram.shape[0], dtype=gram.dtype), xtr.T @ ytr)
    pred = x[:, half:] @ w
    return float(loss_fn(pred, y[:, half:]))


def centerline_scores(data: ProbeData, aux_loss: str) -> dict[str, float]:
    """``probe`` (post hoc linear decoder) and ``head`` (the student's own aux head)."""
    if data.target is None:
        return {}
    loss_fn = resolve_callable(aux_loss)
    half = data.latent.shape[1] // 2
    return {"probe": fit_linear_probe(data.latent, data.target, loss_fn),
            "head": float(loss_fn(data.head[:, half:], data.target[:, half:]))}
