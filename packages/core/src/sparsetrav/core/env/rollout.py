"""``sparsetrav env rollout``: run a task with zero, random or a teacher's actions and show
what happens.

Writes ``rollout.json`` (per-term rewards, terminations, episodes and their success
rate, throughput),
``rewards.png`` (each term's weighted value per step, mean over envs) and,
with a video path, an MP4 of env 0.
"""

from __future__ import annotations

import json
import pathlib
import time
from dataclasses import dataclass

import numpy as np
import torch

from sparsetrav.core.env.vec_env import SparsetravEnv
from sparsetrav.core.progress import progress as progress_bar


@dataclass(frozen=True)
class RolloutConfig:
    steps: int = 200
    actions: str = "zero"  # "zero", "random" (uniform in [-1, 1]) or "policy"
    seed: int = 0
    video: pathlib.Path | None = None

    def __post_init__(self) -> None:
        if self.actions not in ("zero", "random", "policy"):
            raise ValueError(f"actions={self.actions!r}: choose 'zero', 'random' or 'policy'")
        if self.steps < 1:
            raise ValueError(f"steps={self.steps}: need at least one step")


def rollout(env: SparsetravEnv, cfg: RolloutConfig, out: pathlib.Path,
            progress: bool = True, policy=None) -> dict:
    """Step ``env`` for ``cfg.steps``; ``policy(obs) -> actions`` drives it when
    ``cfg.actions == "policy"`` (e.g. a teacher from ``load_teacher``)."""
    if (cfg.actions == "policy") != (policy is not None):
        raise ValueError("rollout: pass a policy exactly when actions='policy'")
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    gen = torch.Generator().manual_seed(cfg.seed)
    terms = np.zeros((cfg.steps, len(env.rewards.names)))
    qpos, times, phases = [], [], []
    terminations: dict[str, float] = {}
    episodes, successes = 0, 0.0
    obs = env.get_observations()
    start = time.perf_counter()
    for step in progress_bar(range(cfg.steps), desc=f"rollout {env.task.name}", unit="step",
                             disable=not progress):
        if cfg.actions == "zero":
            actions = torch.zeros(env.num_envs, env.num_actions)
        elif cfg.actions == "random":
            actions = 2 * torch.rand(env.num_envs, env.num_actions, generator=gen) - 1
        else:
            with torch.inference_mode():
                actions = policy(obs)
        obs, _reward, done, extras = env.step(actions)
        ended = int(done.sum())
        episodes += ended
        if ended:
            successes += float(extras["log"]["Episode/success"]) * ended
        terms[step] = env.rewards.step_terms.mean(dim=0).numpy()
        qpos.append(env.backend.qpos[0].numpy().copy())
        times.append(step * env.dt)
        phases.append(int(obs["phase"][0, 0]))
        for key, value in extras["log"].items():
            if key.startswith("Episode_Termination/"):
                name = key.split("/", 1)[1]
                terminations[name] = terminations.get(name, 0.0) + float(value) * float(done.sum())
    elapsed = time.perf_counter() - start
    summary = {
        "task": env.task.name, "num_envs": env.num_envs, "steps": cfg.steps,
        "actions": cfg.actions, "env_steps_per_s": env.num_envs * cfg.steps / elapsed,
        "reward_terms_mean_per_step": dict(zip(env.rewards.names, terms.mean(axis=0).tolist(),
                                               strict=True)),
        "terminations": terminations,
        "episodes": episodes,
        "success_rate": successes / episodes if episodes else None,
        "phases_env0": sorted(set(phases)),
        "curriculum_level_mean": float(env.curriculum.levels.mean()),
    }
    _plot(terms, env.rewards.names, np.asarray(times), out / "rewards.png", env.task.name)
    if "lidar" in obs.keys():  # noqa: SIM118 - TensorDict membership goes through keys()
        lidar = obs["lidar"][0].numpy()
        summary["lidar_valid_returns_env0"] = int((lidar[..., 3] > 0).sum())
        summary["lidar_png"] = str(_plot_lidar(lidar, out / "lidar_env0.png", env.task.name))
    if cfg.video is not None:
        from sparsetrav.core.render import CameraConfig
        from sparsetrav.core.render.trace_video import render_qpos_trace

        video = pathlib.Path(cfg.video)
        render_qpos_trace(env.backend.model_of_env(0), np.asarray(times), np.stack(qpos),
                          video.parent, video.stem, CameraConfig(),
                          track_body=env.ids.base)
        summary["video"] = str(video.with_suffix(".mp4"))
    (out / "rollout.json").write_text(json.dumps(summary, indent=2))
    return summary


def _plot_lidar(frame: np.ndarray, path: pathlib.Path, title: str) -> pathlib.Path:
    """The last lidar frame of env 0 (A, E, 4): range image (elevation up) and points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.where(frame[..., 3] > 0, frame[..., 3], np.nan)
    fig = plt.figure(figsize=(10, 4.5))
    ax = fig.add_subplot(1, 2, 1)
    im = ax.imshow(rng.T[::-1], cmap="viridis", aspect="auto")  # rows: elevation, top = up
    ax.set_xlabel("azimuth node")
    ax.set_ylabel("elevation node (top = up)")
    fig.colorbar(im, ax=ax, label="range [m] (blank: no return)")
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    pts = frame[frame[..., 3] > 0][:, :3]
    ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=2, c=pts[:, 2], cmap="viridis")
    ax3.scatter([0], [0], [0], marker="^", c="k", s=40)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    fig.suptitle(f"{title}: lidar, env 0, last frame ({len(pts)} returns)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _plot(terms: np.ndarray, names: list[str], t: np.ndarray, path: pathlib.Path,
          title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 5))
    for i, name in enumerate(names):
        ax.plot(t, terms[:, i], label=name, lw=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("weighted reward per step (mean over envs)")
    ax.set_title(f"{title}: reward terms")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
