"""rsl-rl's OnPolicyRunner with a progress bar and a learning curve instead of console dumps.

The curve (one row per iteration: steps, reward, episode length, curriculum
level, success, throughput) is kept in memory and appended to ``curve.csv`` in
the run folder after every iteration (:mod:`~sparsetrav.core.learn.csv_log`), so
a killed run keeps its curve.
``terms.csv`` beside it holds, per iteration, what explains the curve: each
reward term's mean per-second episode value, each termination's share of the
finished episodes, the policy's mean action std and the learning rate.

Beside the latest ``model_<it>.pt`` the runner keeps ``state_<it>.pt`` (or reads a
committed run's ``state_<it>.pt.xz``): the env's
exact snapshot (:mod:`sparsetrav.core.env.snapshot`), the global random
generators and the episode statistics, so that resuming a killed run from
that checkpoint reproduces the uninterrupted run bit for bit (same seed, same
machine and thread count).
"""

from __future__ import annotations

import contextlib
import csv
import io
import pathlib
import random
import statistics

import numpy as np
import torch
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.logger import Logger
from tqdm import tqdm

from sparsetrav.core.checkpoints import CheckpointError, load_checkpoint
from sparsetrav.core.env.snapshot import restore_env, snapshot_env
from sparsetrav.core.learn.csv_log import AppendedCsv
from sparsetrav.core.progress import progress as progress_bar

CURVE_FIELDS = ("iteration", "env_steps", "mean_reward", "mean_episode_length",
                "curriculum_level", "success", "env_steps_per_s")


def _extra_mean(ep_extras: list[dict], key: str) -> float | None:
    values = [float(torch.as_tensor(e[key]).float().mean()) for e in ep_extras if key in e]
    return sum(values) / len(values) if values else None


class CurveLogger(Logger):
    """Records the curve and drives the bar; the TensorBoard writing stays rsl-rl's."""

    def __init__(self, *args, curve_path: pathlib.Path, bar: tqdm, previous: list[dict],
                 **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.curve_path, self.bar, self.rows = curve_path, bar, list(previous)
        self.terms_path = curve_path.with_name("terms.csv")
        self.curve_csv = AppendedCsv(curve_path, CURVE_FIELDS)
        self.terms_csv = AppendedCsv(self.terms_path)
        self.term_rows = [r for r in read_curve(self.terms_path)
                          if r["iteration"] <= (self.rows[-1]["iteration"] if self.rows else -1)]

    def _store_code_state(self) -> list[str]:
        # rsl-rl still writes <run>/git/<repo>.diff (the code state of the run), but its
        # "Storing git diff for ..." line is not for the user's console.
        with contextlib.redirect_stdout(io.StringIO()):
            return super()._store_code_state()

    def _term_row(self, it: int, kwargs: dict) -> dict:
        keys = dict.fromkeys(k for e in self.ep_extras for k in e
                             if k.startswith(("Episode_Reward/", "Episode_Termination/")))
        row = {"iteration": it}
        row.update({k.replace("Episode_", "").lower(): _extra_mean(self.ep_extras, k)
                    for k in keys})
        std = kwargs.get("action_std")
        if std is not None:
            row["action_std"] = float(torch.as_tensor(std).detach().float().mean())
        if kwargs.get("learning_rate") is not None:
            row["learning_rate"] = float(kwargs["learning_rate"])
        return row

    def log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float,
            **kwargs) -> None:
        level = _extra_mean(self.ep_extras, "Curriculum/level_mean")
        success = _extra_mean(self.ep_extras, "Episode/success")
        steps = self.cfg["num_steps_per_env"] * self.num_envs
        row = {
            "iteration": it,
            "env_steps": (self.rows[-1]["env_steps"] if self.rows else 0) + steps,
            "mean_reward": statistics.mean(self.rewbuffer) if self.rewbuffer else float("nan"),
            "mean_episode_length": (statistics.mean(self.lenbuffer) if self.lenbuffer
                                    else float("nan")),
            "curriculum_level": level if level is not None else float("nan"),
            "success": success if success is not None else float("nan"),
            "env_steps_per_s": steps / max(collect_time + learn_time, 1e-9),
        }
        self.rows.append(row)
        self.term_rows.append(self._term_row(it, kwargs))
        with contextlib.redirect_stdout(io.StringIO()):  # keep TensorBoard, drop the dump
            super().log(it=it, start_it=start_it, total_it=total_it, collect_time=collect_time,
                        learn_time=learn_time, **kwargs)
        # Postfix first: the line or frame the update draws shows this iteration's numbers.
        self.bar.set_postfix(reward=f"{row['mean_reward']:.2f}",
                             level=f"{row['curriculum_level']:.2f}",
                             sps=f"{row['env_steps_per_s']:.0f}", refresh=False)
        self.bar.update(1)
        self.curve_csv.sync(self.rows)
        self.terms_csv.sync(self.term_rows)


def write_curve(path: pathlib.Path, rows: list[dict],
                fields: tuple[str, ...] | None = CURVE_FIELDS) -> None:
    """Write ``rows`` atomically as CSV; ``fields=None``: every key any row has, in order."""
    if fields is None:
        fields = tuple(dict.fromkeys(k for row in rows for k in row))
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(path)


def read_curve(path: pathlib.Path) -> list[dict]:
    """The rows of a curve/terms CSV; a last line cut short (a kill during an append) is
    dropped."""
    if not path.exists():
        return []
    with path.open() as fh:
        raw = list(csv.DictReader(fh))
    rows = []
    for i, row in enumerate(raw):
        try:
            rows.append({k: (int(v) if k in ("iteration", "env_steps") else
                             float(v) if v != "" else float("nan")) for k, v in row.items()})
        except (TypeError, ValueError):
            if i < len(raw) - 1:
                raise ValueError(f"{path}: row {i + 1} does not parse ({row})") from None
    return rows


class CurveRunner(OnPolicyRunner):
    """OnPolicyRunner whose logger is a :class:`CurveLogger`."""

    def __init__(self, env, train_cfg: dict, log_dir: str, iterations: int,
                 device: str = "cpu", progress: bool = True) -> None:
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the model summaries
            super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        curve_path = pathlib.Path(log_dir) / "curve.csv"
        previous = read_curve(curve_path)
        # ``iterations`` is the run's planned total; a resumed run starts the bar part-way.
        self.bar = progress_bar(total=max(iterations, len(previous)), initial=len(previous),
                                unit="it", desc=f"train {train_cfg.get('run_name', '')}",
                                disable=not progress)
        self.logger = CurveLogger(log_dir=log_dir, cfg=self.cfg, env_cfg=env.cfg,
                                  num_envs=env.num_envs, is_distributed=self.is_distributed,
                                  gpu_world_size=self.gpu_world_size,
                                  gpu_global_rank=self.gpu_global_rank, device=device,
                                  curve_path=curve_path, bar=self.bar, previous=previous)

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True,
             map_location: str | None = None) -> dict:
        """rsl-rl's ``load``, refusing a bad file with a :class:`CheckpointError` that names it."""
        load_checkpoint(path, keys=CHECKPOINT_KEYS, map_location="cpu")
        try:
            return super().load(path, load_cfg=load_cfg, strict=strict,
                                map_location=map_location)
        except (RuntimeError, KeyError) as exc:  # state dicts that do not fit this run's nets
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
            raise CheckpointError(f"checkpoint {path}: does not fit this run's networks "
                                  f"({first})") from exc

    @property
    def curve(self) -> list[dict]:
        return self.logger.rows

    def learn(self, num_learning_iterations: int, init_at_random_ep_len: bool = False) -> None:
        # An algorithm with exploration bounds (BoundedStdPPO) applies them before the
        # first rollout, at the iteration training starts from (a resume counts on).
        begin = getattr(self.alg, "begin", None)
        if begin is not None:
            begin(self.current_learning_iteration)
        super().learn(num_learning_iterations, init_at_random_ep_len)

    def save(self, path: str, infos: dict | None = None) -> None:
        # State first: a kill between the two writes leaves the previous checkpoint
        # (with its state) as the latest, never a checkpoint without its state.
        state = {
            "iteration": self.current_learning_iteration,
            "env": snapshot_env(self.env),
            "rng": {"torch": torch.get_rng_state(), "numpy": np.random.get_state(),
                    "python": random.getstate()},
            "episodes": {k: getattr(self.logger, k) for k in EPISODE_STATS},
            "learning_rate": self.alg.learning_rate,
        }
        target = resume_state_path(pathlib.Path(path))
        tmp = target.with_suffix(".tmp")
        torch.save(state, tmp)
        tmp.replace(target)  # never a half-written state file beside a checkpoint
        super().save(path, infos)
        # A resume starts from the latest checkpoint, so older states (several MB each
        # at 256 envs, or a compressed one a committed run came with) are dead weight.
        for old in target.parent.glob("state_*.pt*"):
            if old != target:
                old.unlink(missing_ok=True)

    def restore(self, checkpoint: pathlib.Path) -> bool:
        """Load ``checkpoint`` and, when its state file exists, the exact run state.

        Returns whether the resume is exact. Without a state file (a checkpoint
        copied alone, e.g. the committed ones) training continues from the
        weights and optimizer with freshly reset envs.
        """
        configured_lr = self.alg.learning_rate
        self.load(str(checkpoint))
        it = self.current_learning_iteration
        # Rows after the checkpoint were logged by iterations that will run again.
        self.logger.rows[:] = [r for r in self.logger.rows if r["iteration"] <= it]
        self.logger.term_rows[:] = [r for r in self.logger.term_rows if r["iteration"] <= it]
        # A checkpoint copied without its curve (weights only) still counts its iterations.
        restart_bar(self.bar, max(len(self.logger.rows), it + 1))
        state_path = saved_state_path(checkpoint)
        exact = state_path is not None
        if exact:
            state = load_checkpoint(state_path, keys=STATE_KEYS, map_location=None,
                                    kind="resume state")
            try:
                restore_env(self.env, state["env"])
            except ValueError as err:
                raise ValueError(f"{state_path}: {err}. To go on from the weights alone (not "
                                 "bit-exact; e.g. after a reward change), delete this state "
                                 "file and resume again") from None
            torch.set_rng_state(state["rng"]["torch"])
            np.random.set_state(state["rng"]["numpy"])
            random.setstate(state["rng"]["python"])
            for key, value in state["episodes"].items():
                setattr(self.logger, key, value)
        # The optimizer's saved param groups carry the learning rate of the moment it was
        # saved; rsl-rl never resets it under a fixed schedule, so a resumed run would keep
        # it whatever its config says. The adaptive schedule's own value resumes exactly;
        # otherwise the run's config decides.
        adaptive = self.alg.schedule == "adaptive"
        lr = state.get("learning_rate", configured_lr) if exact and adaptive else configured_lr
        self.alg.learning_rate = lr
        for group in self.alg.optimizer.param_groups:
            group["lr"] = lr
        # The checkpoint holds the last finished iteration; continue after it.
        self.current_learning_iteration = it + 1
        return exact


# What an rsl-rl OnPolicyRunner checkpoint and a resume state file must hold.
CHECKPOINT_KEYS = ("actor_state_dict", "critic_state_dict", "optimizer_state_dict", "iter")
STATE_KEYS = ("env", "rng", "episodes")

# rsl-rl Logger attributes that carry episodes across iterations (the curve's inputs).
EPISODE_STATS = ("rewbuffer", "lenbuffer", "cur_reward_sum", "cur_episode_length",
                 "tot_timesteps", "tot_time")


def restart_bar(bar: tqdm, done: int) -> None:
    """Start ``bar`` over at ``done`` iterations already run: the rate and ETA count only
    the iterations this process runs (``update(done)`` would count the resumed ones as
    done in no time: a 2562-iteration resume showed 29 it/s for a 0.3 it/s run)."""
    bar.reset(total=bar.total)
    bar.initial = bar.n = bar.last_print_n = done
    bar.refresh()


def resume_state_path(checkpoint: pathlib.Path) -> pathlib.Path:
    """``model_<it>.pt`` → ``state_<it>.pt`` in the same folder."""
    return checkpoint.with_name(checkpoint.name.replace("model_", "state_", 1))


def saved_state_path(checkpoint: pathlib.Path) -> pathlib.Path | None:
    """The state file beside ``checkpoint``: ``state_<it>.pt``, else its xz-compressed
    ``state_<it>.pt.xz`` (what a committed run carries, :mod:`~sparsetrav.core.learn.slim`),
    else None."""
    plain = resume_state_path(checkpoint)
    for path in (plain, plain.with_name(plain.name + ".xz")):
        if path.exists():
            return path
    return None
