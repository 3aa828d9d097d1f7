"""Outputs of the levels suite: ``levels.json``, ``levels.md`` and ``levels.png``.

``levels.json``: ``{"task", "checkpoint", "success", "ci_method", ..., "levels": [{"level",
"profile", "episodes", "successes", "rate", "ci95": [lo, hi], "env_successes",
"terminations": {kind: count}, "steps", "wall_s"}]}`` (rates and bounds as fractions).
``levels.md``: one table row per level. ``levels.png``: rate and interval per level.
"""

from __future__ import annotations

import json
import pathlib

from sparsetrav.core.figures import write_figure


def pct(x: float) -> str:
    return f"{100 * x:.1f}"


def row_label(row: dict) -> str:
    """``0.25``, or ``1 (validation)`` for the validation profile's row."""
    return f"{row['level']:g}" + ("" if row["profile"] == "training" else f" ({row['profile']})")


def terminations_text(counts: dict) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items() if v) or "–"


def levels_markdown(results: dict) -> str:
    lines = [f"# Levels: {results['task']} (`{results['checkpoint']}`)", "",
             f"Success: {results['success']}. Mean actions, one episode per env, "
             f"{results['episodes_per_level']} per level; 95 % intervals "
             f"{results['ci_method']}. The training profile with the curriculum frozen at the "
             "level (balance assist as the level sets it); *validation*: the sim-to-sim "
             "profile at level 1.", "",
             "| level | episodes | successes | rate [%] | 95 % CI [%] | env success | "
             "terminations |", "|---|---:|---:|---:|---|---:|---|"]
    for r in results["levels"]:
        lo, hi = r["ci95"]
        lines.append(f"| {row_label(r)} | {r['episodes']} | {r['successes']} | {pct(r['rate'])} "
                     f"| {pct(lo)}–{pct(hi)} | {r['env_successes']} | "
                     f"{terminations_text(r['terminations'])} |")
    return "\n".join(lines) + "\n"


def plot_levels(results: dict, path: pathlib.Path) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for profile, marker in (("training", "o"), ("validation", "s")):
        rows = [r for r in results["levels"] if r["profile"] == profile]
        if not rows:
            continue
        x = [r["level"] + (0.02 if profile == "validation" else 0.0) for r in rows]
        y = [100 * r["rate"] for r in rows]
        err = [[100 * (r["rate"] - r["ci95"][0]) for r in rows],
               [100 * (r["ci95"][1] - r["rate"]) for r in rows]]
        ax.errorbar(x, y, yerr=err, marker=marker, capsize=3, label=f"{profile} profile",
                    linestyle="-" if profile == "training" else "none")
    ax.set(xlabel="curriculum level", ylabel="success [%]", ylim=(-2, 102),
           title=f"{results['task']}: success at fixed levels (95 % CI)")
    ax.grid(alpha=0.3)
    ax.legend()
    return write_figure(fig, path, dpi=100)


def write_levels_report(results: dict, out: pathlib.Path) -> dict[str, str]:
    out.mkdir(parents=True, exist_ok=True)
    files = {"json": out / "levels.json", "markdown": out / "levels.md",
             "png": out / "levels.png"}
    files["markdown"].write_text(levels_markdown(results))
    plot_levels(results, files["png"])
    names = {k: str(v) for k, v in files.items()}
    files["json"].write_text(json.dumps({**results, "files": names}, indent=2) + "\n")
    return names
