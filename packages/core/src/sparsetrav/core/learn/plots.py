"""The learning curve as pictures: reward, episode length, curriculum level, throughput
(``curve.png``); reward terms, terminations and action noise (``terms.png``)."""

from __future__ import annotations

import pathlib

from sparsetrav.core.figures import write_figure


def plot_curve(rows: list[dict], path: pathlib.Path, title: str) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["env_steps"] / 1e6 for r in rows]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex=True)
    for ax, key, label in ((axes[0, 0], "mean_reward", "mean episode reward"),
                           (axes[0, 1], "mean_episode_length", "mean episode length [steps]"),
                           (axes[1, 0], "curriculum_level", "curriculum level (mean)"),
                           (axes[1, 1], "env_steps_per_s", "env steps/s (with learning)")):
        ax.plot(steps, [r[key] for r in rows])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("env steps [M]")
    return save_figure(fig, title, path)


def plot_terms(rows: list[dict], path: pathlib.Path, title: str) -> pathlib.Path | None:
    """``terms.csv`` rows as three panels; None when there are no rows."""
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    its = [r["iteration"] for r in rows]
    keys = list(dict.fromkeys(k for r in rows for k in r))
    fig, axes = plt.subplots(3, 1, figsize=(10, 10), sharex=True)
    panels = ((axes[0], "reward/", "episode reward per second, by term"),
              (axes[1], "termination/", "share of finished episodes"))
    for ax, prefix, label in panels:
        for key in (k for k in keys if k.startswith(prefix)):
            ax.plot(its, [r.get(key, float("nan")) for r in rows], lw=1,
                    label=key.removeprefix(prefix))
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[0].set_yscale("symlog", linthresh=1.0)  # falls (-200) and small limit terms
    axes[2].plot(its, [r.get("action_std", float("nan")) for r in rows])
    axes[2].set_ylabel("mean action std (policy noise)")
    axes[2].set_xlabel("iteration")
    axes[2].grid(alpha=0.3)
    return save_figure(fig, title, path)


def save_figure(fig, title: str, path: pathlib.Path) -> pathlib.Path:
    """Title, tight layout, write ``path`` at 100 dpi, close the figure; returns ``path``."""
    return write_figure(fig, path, dpi=100, title=title)
