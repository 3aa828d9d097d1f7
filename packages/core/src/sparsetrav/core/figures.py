"""Writing a finished matplotlib figure to a PNG: the one place that lays it out, creates
the folder, saves at a chosen resolution and frees the figure."""

from __future__ import annotations

import pathlib


def write_figure(fig, path, dpi: int = 100, title: str | None = None) -> pathlib.Path:
    """Optional suptitle, tight layout, ``path``'s folder created, saved at ``dpi``, the
    figure closed (pyplot keeps every open figure alive otherwise); returns ``path``."""
    import matplotlib.pyplot as plt

    if title is not None:
        fig.suptitle(title)
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
