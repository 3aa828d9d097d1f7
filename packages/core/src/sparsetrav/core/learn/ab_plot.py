"""Training runs overlaid at equal env steps: the picture an A/B of a setting is judged by.

``python -m sparsetrav.core.learn.ab_plot RUN_A RUN_B [RUN ...] --from-iteration K
--out ab.png`` reads each run folder's ``curve.csv`` and ``terms.csv`` and draws, against
env steps since iteration K (the iteration both runs resumed from, or 0), the per-iteration
success share, the mean curriculum level, the mean episode reward, the share of finished
episodes that failed (every ``termination/*`` column but time-outs and successes) and the
mean action std. A JSON beside the PNG holds each run's means over its last
``--window`` iterations at the largest env-step count every run reached, so the runs are
compared at equal steps, not at equal wall time.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import pathlib

from sparsetrav.core.learn.plots import save_figure

NOT_FAILURES = ("termination/time_out", "termination/success")


def _rows(path: pathlib.Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as f:
        out = []
        for row in csv.DictReader(f):
            try:
                out.append({k: float(v) if v not in ("", None) else math.nan
                            for k, v in row.items()})
            except (TypeError, ValueError):
                continue  # a line cut short by a kill
        return out


def load_run(run_dir: pathlib.Path, from_iteration: int) -> list[dict]:
    """Per-iteration rows after ``from_iteration``: env_steps (since then), success, level,
    reward, failed (share of finished episodes), action_std."""
    curve = [r for r in _rows(run_dir / "curve.csv") if r["iteration"] > from_iteration]
    terms = {int(r["iteration"]): r for r in _rows(run_dir / "terms.csv")}
    if not curve:
        return []
    start = curve[0]["env_steps"] - (curve[1]["env_steps"] - curve[0]["env_steps"]
                                     if len(curve) > 1 else 0.0)
    out = []
    for r in curve:
        t = terms.get(int(r["iteration"]), {})
        # One minus the shares that are no failure: an episode can end by two failure
        # kinds at once (base too low and tilted), so summing those would count it twice.
        ended_ok = [t.get(k, 0.0) for k in NOT_FAILURES]
        failed = 1.0 - sum(0.0 if math.isnan(v) else v for v in ended_ok)
        out.append({"iteration": int(r["iteration"]), "env_steps": r["env_steps"] - start,
                    "success": r.get("success", math.nan),
                    "level": r.get("curriculum_level", math.nan),
                    "reward": r.get("mean_reward", math.nan),
                    "failed": failed if t else math.nan,
                    "action_std": t.get("action_std", math.nan)})
    return out


def _nanmean(values: list[float]) -> float:
    kept = [v for v in values if not math.isnan(v)]
    return sum(kept) / len(kept) if kept else math.nan


def summary(runs: dict[str, list[dict]], window: int) -> dict:
    """Each run's means over its last ``window`` iterations up to the common env steps."""
    common = min((rows[-1]["env_steps"] for rows in runs.values() if rows), default=0.0)
    out = {"common_env_steps": common, "window": window, "runs": {}}
    for name, rows in runs.items():
        upto = [r for r in rows if r["env_steps"] <= common][-window:]
        out["runs"][name] = {"iterations": len(rows), "env_steps": rows[-1]["env_steps"]
                             if rows else 0.0,
                             **{k: _nanmean([r[k] for r in upto])
                                for k in ("success", "level", "reward", "failed", "action_std")}}
    return out


def plot_ab(runs: dict[str, list[dict]], path: pathlib.Path, title: str) -> pathlib.Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (("success", "success share per iteration"), ("level", "curriculum level (mean)"),
              ("reward", "mean episode reward"), ("failed", "failed share of ended episodes"),
              ("action_std", "mean action std"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.3 * len(panels)), sharex=True)
    for ax, (key, label) in zip(axes, panels, strict=True):
        for name, rows in runs.items():
            ax.plot([r["env_steps"] / 1e6 for r in rows], [r[key] for r in rows], lw=1,
                    label=name)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("env steps since the common start [M]")
    return save_figure(fig, title, path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=pathlib.Path, help="run folders (NAME=DIR or DIR)")
    ap.add_argument("--from-iteration", type=int, default=0)
    ap.add_argument("--window", type=int, default=20)
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("ab.png"))
    ap.add_argument("--title", default="A/B at equal env steps")
    args = ap.parse_args(argv)
    runs = {}
    for spec in map(str, args.runs):
        name, _, folder = spec.rpartition("=") if "=" in spec else (None, "", spec)
        folder = pathlib.Path(folder)
        if not (folder / "curve.csv").exists():
            ap.error(f"{folder}: no curve.csv (give a `sparsetrav train` run folder)")
        runs[name or folder.name] = load_run(folder, args.from_iteration)
    plot_ab(runs, args.out, args.title)
    result = summary(runs, args.window)
    args.out.with_suffix(".json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    print(f"wrote {args.out} and {args.out.with_suffix('.json')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
