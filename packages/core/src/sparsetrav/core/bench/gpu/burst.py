"""Stage ``burst``: a committed teacher resumed on the device until the deadline, then slimmed.

The checkpoint folder is copied into the work folder and its ``config.yaml``
rewritten for the device (:func:`~.envs.on_device`: env count and warp backend;
``save_interval`` so that a checkpoint lands about every :data:`SAVE_EVERY_S`);
then ``train_teacher(resume=...)`` runs, the project's own ``sparsetrav train
--resume``. Committed checkpoints have no resume state file, so training goes on
from the weights, optimizer and normalizers with fresh episodes.

Time: the iterations are planned from the PPO throughput the ``throughput`` stage
measured at this env count, to end :data:`END_MARGIN_S` before the deadline;
a timer sends SIGINT at the deadline in case the plan was optimistic, which
``train_teacher`` takes as Ctrl-C (the latest checkpoint stays). Whatever
happened, :func:`collect` slims the newest readable checkpoint into ``OUT`` with
its curve.
"""

from __future__ import annotations

import dataclasses
import math
import os
import pathlib
import re
import shutil
import signal
import statistics
import threading
import time

from sparsetrav.core.bench.gpu.envs import checkpoint_config, on_device
from sparsetrav.core.bench.gpu.record import Record, finite

SAVE_EVERY_S = 30.0  # seconds of training between checkpoints (a kill loses at most this)
END_MARGIN_S = 20.0  # planned end before the deadline: final save, plots, slimming
SAFETY = 0.85  # share of the measured PPO throughput the plan counts on
CPU_HOURS = 3.0  # the target: more env steps than this many hours of the committed CPU runs


def plan_iterations(seconds: float, ppo_sps: float | None, num_envs: int,
                    steps_per_env: int, cap: int | None = None) -> int:
    """Iterations that fit ``seconds`` at ``SAFETY`` x ``ppo_sps`` (at least 1; ``cap`` at most).

    Without a throughput figure the plan is ``cap`` (or a large number): the deadline's
    SIGINT ends the run.
    """
    if ppo_sps is None or not ppo_sps > 0:
        planned = cap or 10**6
    else:
        planned = max(1, math.floor(seconds * SAFETY * ppo_sps / (num_envs * steps_per_env)))
    return min(planned, cap) if cap else planned


def save_interval(ppo_sps: float | None, num_envs: int, steps_per_env: int) -> int:
    """Iterations between checkpoints for one about every ``SAVE_EVERY_S`` seconds."""
    if ppo_sps is None or not ppo_sps > 0:
        return 10
    return max(1, round(SAVE_EVERY_S * ppo_sps / (num_envs * steps_per_env)))


def checkpoint_iteration(path: pathlib.Path) -> int:
    return int(re.fullmatch(r"model_(\d+)\.pt", path.name).group(1))


def cpu_reference(curve_csv: pathlib.Path) -> dict:
    """What ``CPU_HOURS`` of the committed run give: its median env-steps/s times the hours."""
    from sparsetrav.core.learn.curve_runner import read_curve

    rates = [r["env_steps_per_s"] for r in read_curve(curve_csv)
             if math.isfinite(r["env_steps_per_s"])]
    median = statistics.median(rates) if rates else None
    return {"cpu_env_steps_per_s_median": finite(median), "cpu_hours": CPU_HOURS,
            "env_steps": round(median * CPU_HOURS * 3600) if median else None}


@dataclasses.dataclass
class Deadline:
    """SIGINT to this process at ``epoch`` (time.time()), unless cancelled first."""

    epoch: float

    def __post_init__(self) -> None:
        delay = max(0.0, self.epoch - time.time())
        self._timer = threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT))
        self._timer.daemon = True
        self._timer.start()

    def cancel(self) -> None:
        self._timer.cancel()


def prepare(params: dict, run_dir: pathlib.Path) -> tuple:
    """Copy the checkpoint folder to ``run_dir`` and write its device config; return
    ``(cfg, start_iteration)``."""
    from sparsetrav.core.config import save_yaml
    from sparsetrav.core.learn.curve_runner import CURVE_FIELDS, read_curve, write_curve
    from sparsetrav.core.learn.teacher import latest_checkpoint

    if run_dir.exists():
        shutil.rmtree(run_dir)
    shutil.copytree(params["checkpoint"], run_dir)
    start_it = checkpoint_iteration(latest_checkpoint(run_dir))
    # Rows after the checkpoint belong to iterations the resume runs again; dropped now
    # (the runner would at its first iteration) so a run stopped before one counts none.
    for name, fields in (("curve.csv", CURVE_FIELDS), ("terms.csv", None)):
        if (run_dir / name).exists():
            rows = [r for r in read_curve(run_dir / name) if r["iteration"] <= start_it]
            write_curve(run_dir / name, rows, fields=fields)
    base = checkpoint_config(run_dir)
    cfg = on_device(base, params["device"], params["cuda_graph"], params["num_envs"],
                    tuple(params.get("task_overrides", ())))
    every = save_interval(params.get("ppo_sps"), cfg.num_envs, cfg.num_steps_per_env)
    cfg = dataclasses.replace(cfg, save_interval=every)
    save_yaml(cfg, run_dir / "config.yaml")
    return cfg, start_it


def collect(run_dir: pathlib.Path, out: pathlib.Path, start_it: int, title: str) -> dict:
    """Slim the newest readable checkpoint newer than ``start_it`` into ``out`` with the
    curve, terms and config; the figures of the new rows."""
    from sparsetrav.core.checkpoints import CheckpointError
    from sparsetrav.core.learn.curve_runner import read_curve
    from sparsetrav.core.learn.plots import plot_curve
    from sparsetrav.core.learn.slim import slim_checkpoint

    found = {}
    newer = sorted((p for p in run_dir.glob("model_*.pt") if checkpoint_iteration(p) > start_it),
                   key=checkpoint_iteration, reverse=True)
    for path in newer:  # a SIGINT during a save can leave the newest one cut off
        try:
            before, after = slim_checkpoint(path, out / path.name)
        except (CheckpointError, RuntimeError, EOFError, KeyError, ValueError) as exc:
            found.setdefault("unreadable", []).append(f"{path.name}: {exc}"[:300])
            continue
        found.update(checkpoint=path.name, checkpoint_bytes=after, unslimmed_bytes=before)
        break
    rows = read_curve(run_dir / "curve.csv")
    new = [r for r in rows if r["iteration"] > start_it]
    for name, target in (("curve.csv", "curve.csv"), ("terms.csv", "terms.csv"),
                         ("config.yaml", "gpu_config.yaml")):
        if (run_dir / name).exists():
            shutil.copyfile(run_dir / name, out / target)
    if rows:
        plot_curve(rows, out / "curve.png", title)
    if new:
        rates = [r["env_steps_per_s"] for r in new[1:] or new]  # the first holds the warm-up
        before = [r["env_steps"] for r in rows if r["iteration"] <= start_it]
        last = new[-1]
        found.update(iterations_run=len(new), last_iteration=last["iteration"],
                     env_steps_added=last["env_steps"] - (before[-1] if before else 0),
                     env_steps_total=last["env_steps"],
                     ppo_env_steps_per_s_median=finite(statistics.median(rates)),
                     last_mean_reward=finite(last["mean_reward"]),
                     last_curriculum_level=finite(last["curriculum_level"]),
                     last_success=finite(last["success"]))
    return found


def run(params: dict, rec: Record) -> None:
    from sparsetrav.core.learn.teacher import train_teacher

    out, work = pathlib.Path(params["out"]), pathlib.Path(params["work"])
    run_dir = work / "burst-run"
    deadline = Deadline(params["deadline_epoch"])
    start, start_it, title = time.perf_counter(), None, "teacher"
    try:
        cfg, start_it = prepare(params, run_dir)
        title = f"{cfg.task} teacher, {cfg.num_envs} envs on {params['device']}"
        rec.update(checkpoint_dir=str(params["checkpoint"]), task=cfg.task,
                   num_envs=cfg.num_envs, device=params["device"], start_iteration=start_it,
                   save_interval=cfg.save_interval,
                   cpu_reference=cpu_reference(run_dir / "curve.csv"))
        left = params["deadline_epoch"] - time.time() - END_MARGIN_S - params.get("setup_s", 0.0)
        planned = plan_iterations(left, params.get("ppo_sps"), cfg.num_envs,
                                  cfg.num_steps_per_env, params.get("max_iterations"))
        rec.update(planned_iterations=planned, planned_for_s=round(left, 1))
        summary = train_teacher(cfg, resume=run_dir, progress=False,
                                total_iterations=start_it + 1 + planned,
                                resume_overrides=tuple(params.get("resume_overrides", ())))
        rec.update(interrupted=summary["interrupted"], exact_resume=summary["exact_resume"])
    except KeyboardInterrupt:  # the deadline outside learn(): before it, or while plotting
        rec.update(interrupted=True)
    finally:
        deadline.cancel()
        if start_it is not None:
            rec.update(**collect(run_dir, out, start_it, title),
                       wall_s=round(time.perf_counter() - start, 1))
