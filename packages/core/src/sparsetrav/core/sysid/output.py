"""Write an analysis: ``summary.json``, ``fitted.yaml``, ``report.md`` / ``report.html``, PNG plots.

Everything goes to a temporary sibling folder first and is renamed into place
at the end, so an error never leaves a half-written ``--out``.
"""

from __future__ import annotations

import html
import json
import pathlib
import shutil
import tempfile

import numpy as np

from sparsetrav.core.sysid.analyze import Analysis


def _plot_channel(analysis: Analysis, name: str, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    st = analysis.result.states[name]
    ch = st.channel
    base = st.baseline_residual
    ext = st.residual
    joints = np.unique(ch.joint)
    worst = max(joints, key=lambda j: float(np.mean(base[ch.joint == j] ** 2)))
    rows = ch.joint == worst
    t = ch.times[rows]
    measured = ch.measured_of(worst) if hasattr(ch, "measured_of") else np.zeros(t.size)
    fig, ax = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    row_names = getattr(ch, "row_names", None) or analysis.log.joint_names
    label = row_names[worst] if worst >= 0 else name
    ax[0].plot(t, measured, "k", lw=1, label="measured")
    ax[0].plot(t, measured + base[rows], "tab:red", lw=0.8, label="baseline")
    ax[0].plot(t, measured + ext[rows], "tab:blue", lw=0.8, ls="--", label="extended")
    ax[0].set_ylabel(f"{label} [{ch.unit}]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, base[rows], "tab:red", lw=0.8, label="baseline residual")
    ax[1].plot(t, ext[rows], "tab:blue", lw=0.8, label="extended residual")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel(f"residual [{ch.unit}]")
    ax[1].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{name} channel, {label} (largest baseline residual)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _markdown(analysis: Analysis, plots: list[str]) -> str:
    s = analysis.summary
    lines = [f"# Model-gap report: {analysis.log.path.name}", ""]
    if analysis.log.truncated:
        lines += ["The bag was never closed; it was read up to its last complete chunk.", ""]
    lines += ["## Channels (held-out RMSE)", "", "| channel | baseline | extended | change |",
              "|---|---|---|---|"]
    for name, c in s["channels"].items():
        unit = analysis.channels[name].unit
        b, e = c["baseline_rmse"], c["extended_rmse"]
        lines.append(f"| {name} | {b:.4g} {unit} | {e:.4g} {unit} | "
                     f"{100 * (e - b) / b if b else 0:+.0f}% |")
    lines += ["", "## Effects (in the order accepted)", ""]
    if not s["effects"]:
        lines.append("No effect: no library effect beats its null threshold.")
    asym = {a.effect.name: a.asymptotic for a in analysis.result.accepted}
    for eff in s["effects"]:
        params = ", ".join(
            f"{k} = {v:.4g} [{eff['intervals'][k][0]:.4g}, {eff['intervals'][k][1]:.4g}]"
            + (f" (Jacobian ±{asym[eff['name']][k]:.2g})" if k in asym[eff["name"]] else "")
            for k, v in eff["params"].items())
        gains = ", ".join(f"{c} {100 * g:.1f}%" for c, g in eff["heldout_gain"].items())
        lines.append(f"- **{eff['name']}**: {params}; held-out gain {gains}")
    for w in analysis.result.withdrawn:
        lines.append(f"- withdrawn: {w.effect.name} fitted {w.values} but left its channel "
                     "structured (an effect outside the library?); not named")
    lines += ["", "## Unexplained structure", ""]
    if not s["unexplained"]:
        lines.append("None: the remaining residuals are at their noise floor.")
    for u in s["unexplained"]:
        lines.append(f"- {u['channel']}: joints {', '.join(u['where']['joints'])}; windows "
                     f"{u['where']['windows_s']} s; residual RMS {u['residual']:.4g}")
    lines += ["", "## Candidates per step", "", "| step | effect | channel | held-out gain | "
              "threshold |", "|---|---|---|---|---|"]
    for c in analysis.result.candidates:
        lines.append(f"| {c.step} | {c.name} | {c.channel} | {100 * c.gain:.2f}% | "
                     f"{100 * c.threshold:.2f}% |")
    if analysis.notes:
        lines += ["", "## Notes", ""] + [f"- {n}" for n in analysis.notes]
    lines += [""] + [f"![{p}]({p})" for p in plots]
    return "\n".join(lines) + "\n"


def _html(markdown: str) -> str:
    body = []
    for line in markdown.splitlines():
        if line.startswith("!["):
            src = line[line.index("(") + 1:-1]
            body.append(f'<img src="{html.escape(src)}">')
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{html.escape(line.lstrip('# '))}</h{level}>")
        elif line:
            body.append(f"<p>{html.escape(line)}</p>")
    return "<!doctype html><meta charset=utf-8><title>sysid report</title>\n" + "\n".join(body)


def write_outputs(analysis: Analysis, out: str | pathlib.Path) -> pathlib.Path:
    """Write the outputs into ``out`` (replaced atomically by rename)."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        (tmp / "summary.json").write_text(json.dumps(analysis.summary, indent=2))
        (tmp / "fitted.yaml").write_text(analysis.extension.to_yaml(str(analysis.log.path)))
        plots = []
        for name in analysis.result.states:
            png = f"{name}.png"
            _plot_channel(analysis, name, tmp / png)
            plots.append(png)
        md = _markdown(analysis, plots)
        (tmp / "report.md").write_text(md)
        (tmp / "report.html").write_text(_html(md))
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
