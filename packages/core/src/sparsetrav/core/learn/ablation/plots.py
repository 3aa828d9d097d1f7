"""The ablation as a picture: BC loss per phase (grouped bars) and the centerline probe."""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from sparsetrav.core.figures import write_figure


def plot_ablation(result: dict, path: pathlib.Path) -> pathlib.Path:
    rows = result["variants"]
    cols = list(rows[0]["bc"])
    labels = [r["label"] for r in rows]
    fig, (ax_bc, ax_cl) = plt.subplots(1, 2, figsize=(11, 4),
                                       gridspec_kw={"width_ratios": [3, 1.3]})
    width = 0.8 / len(rows)
    x = np.arange(len(cols))
    for i, r in enumerate(rows):
        ax_bc.bar(x + i * width, [100 * r["bc"][c] for c in cols], width, label=r["label"])
    ax_bc.set_xticks(x + 0.4 - width / 2, cols)
    ax_bc.set_ylabel("BC loss (x 1e-2)")
    ax_bc.set_title(f"{result['task']}: BC loss after stage i (held-out rollouts)")
    ax_bc.legend(fontsize=8)
    probe = [100 * r["centerline_probe"] if r["centerline_probe"] is not None else 0.0
             for r in rows]
    ax_cl.bar(np.arange(len(rows)), probe, color="tab:gray")
    ax_cl.set_xticks(np.arange(len(rows)), labels, rotation=30, ha="right", fontsize=8)
    ax_cl.set_title("centerline probe (x 1e-2)")
    return write_figure(fig, path, dpi=110)
