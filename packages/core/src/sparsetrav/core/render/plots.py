"""Plots of a hold trace: base height, battery voltage, thermal state, contact forces."""

from __future__ import annotations

import pathlib

from sparsetrav.core.figures import write_figure


def plot_hold_trace(trace, path: pathlib.Path, title: str,
                    v_nom: float | None = None, v_min: float | None = None) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")  # offscreen
    import matplotlib.pyplot as plt

    t = trace.time
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    axes[0].plot(t, trace.base_height[:, 0])
    axes[0].set_ylabel("base height [m]")
    axes[1].plot(t, trace.voltage[:, 0], label="V (env 0)")
    for level, label in ((v_nom, "V_nom"), (v_min, "V_min")):
        if level is not None:
            axes[1].axhline(level, ls="--", lw=0.8, color="gray")
            axes[1].text(t[0], level, label, va="bottom", fontsize=8, color="gray")
    axes[1].set_ylabel("battery [V]")
    axes[2].plot(t, trace.thermal_max[:, 0])
    axes[2].axhline(0.8, ls="--", lw=0.8, color="tab:red")
    axes[2].text(t[0], 0.8, "penalty threshold 0.8", va="bottom", fontsize=8, color="tab:red")
    axes[2].set_ylim(-0.02, 1.05)
    axes[2].set_ylabel("hottest integrator I")
    for limb, force in trace.contact_force.items():
        axes[3].plot(t, force[:, 0], label=limb)
    if trace.contact_force:
        axes[3].legend(fontsize=8, ncol=4)
    axes[3].set_ylabel("|contact force| [N]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    return write_figure(fig, path, dpi=100, title=title)


__all__ = ["plot_hold_trace"]
