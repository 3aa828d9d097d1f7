"""``distill(cfg)``: the three stages in sequence on one student, with a bar and a curve.

A run folder ``<runs>/distill_<task>-<stamp>/`` holds ``config.yaml`` (the full
:class:`DistillConfig`), ``model_<it>.pt`` checkpoints and ``curve.csv`` (one
row per iteration: stage, BC loss overall and per phase, aux loss, value and
surrogate loss, BC-anchor weight, mean episode reward and length). A
checkpoint is the stage algorithm's ``save()`` dict (rsl-rl keys) plus
``student_state_dict`` (always), ``stage``, ``iter`` and ``config`` (plain
data of the DistillConfig), so export needs only the checkpoint.

The loop is rsl-rl's ``OnPolicyRunner.learn`` (act, step, process_env_step,
compute_returns, update) without its logger: stages hand the same student on.
"""

from __future__ import annotations

import collections
import contextlib
import io
import pathlib
import statistics
import time

import torch
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict

from sparsetrav.core.config import save_yaml, to_data
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.action_space import ActionSpace
from sparsetrav.core.learn.curve_runner import write_curve
from sparsetrav.core.learn.distill.distill_config import (
    CRITIC_GROUPS,
    STUDENT_GROUPS,
    DistillConfig,
)
from sparsetrav.core.learn.distill.phase_teachers import PhaseTeacher, load_phase_teacher
from sparsetrav.core.learn.distill.stages import (
    CriticWarmup,
    PhaseDistillation,
    RegularizedPPO,
    with_teacher_group,
)
from sparsetrav.core.learn.teacher import latest_checkpoint, new_run_dir, seed_everything
from sparsetrav.core.progress import progress as progress_bar

STAGES = ("distill", "warmup", "ppo")


class EpisodeStats:
    """Mean return and length of the last 100 finished episodes."""

    def __init__(self, num_envs: int) -> None:
        self.ret = torch.zeros(num_envs, dtype=torch.float64)
        self.len = torch.zeros(num_envs, dtype=torch.long)
        self.returns: collections.deque = collections.deque(maxlen=100)
        self.lengths: collections.deque = collections.deque(maxlen=100)

    def step(self, rewards: torch.Tensor, dones: torch.Tensor) -> None:
        self.ret += rewards.double().view(-1)
        self.len += 1
        done = torch.nonzero(dones.view(-1)).flatten()
        self.returns.extend(self.ret[done].tolist())
        self.lengths.extend(self.len[done].tolist())
        self.ret[done], self.len[done] = 0.0, 0

    def means(self) -> tuple[float, float]:
        nan = float("nan")
        return (statistics.mean(self.returns) if self.returns else nan,
                statistics.mean(self.lengths) if self.lengths else nan)


def build_student(cfg: DistillConfig, obs: TensorDict, num_actions: int) -> torch.nn.Module:
    """The student by ``class_name``: groups proprio, command, lidar; a Gaussian head whose
    mean is the BC output (stage i) and which PPO samples from (stages ii, iii)."""
    missing = [g for g in STUDENT_GROUPS if g not in obs]
    if missing:
        raise ValueError(f"task {cfg.task!r} gives no {missing} group (the student needs "
                         f"{list(STUDENT_GROUPS)}; is task.lidar off?)")
    kwargs = {"encoder": cfg.encoder,
              "distribution_cfg": {"class_name": "GaussianDistribution",
                                   "init_std": cfg.student_init_std},
              **cfg.student_kwargs}
    student_class = resolve_callable(cfg.student_class)
    with contextlib.redirect_stdout(io.StringIO()):
        return student_class(obs, {"student": list(STUDENT_GROUPS)}, "student", num_actions,
                             **kwargs)


def build_critic(cfg: DistillConfig, obs: TensorDict) -> MLPModel:
    groups = [g for g in CRITIC_GROUPS if g in obs]
    return MLPModel(obs, {"critic": groups}, "critic", 1, hidden_dims=list(cfg.critic_hidden),
                    activation="elu", obs_normalization=True)


class DistillRun:
    """One distillation run: env, teachers, student, critic, curve and checkpoints."""

    def __init__(self, cfg: DistillConfig, progress: bool = True,
                 teacher: PhaseTeacher | None = None) -> None:
        self.cfg = cfg
        self.run_dir = pathlib.Path(".")  # set by distill() once the inputs are checked
        overrides = ([f"task.{o}" for o in cfg.task_overrides] + ["task.lidar=true"]
                     + [f"env.{o}" for o in cfg.env_overrides] + [f"env.seed={cfg.seed}"])
        self.env = make_env(cfg.task, cfg.num_envs, overrides)
        self.obs = self.env.get_observations()
        self.phases = tuple(self.env.task.phases)
        if cfg.aux_centerline and "aux" not in self.obs:
            raise ValueError(f"task {cfg.task!r} has no 'aux' centerline target: use "
                             "--no-aux-centerline")
        na = self.env.num_actions
        self.teacher = teacher or load_phase_teacher(cfg.teachers, cfg.task, self.phases,
                                                     self.obs, na, ActionSpace.of_env(self.env))
        self.student = build_student(cfg, self.obs, na)
        self.critic = build_critic(cfg, self.obs)
        self.aux_fn = resolve_callable(cfg.aux_loss) if cfg.aux_centerline else None
        self.rows: list[dict] = []
        self.iteration = 0
        self.env_steps = 0
        self.episodes = EpisodeStats(cfg.num_envs)
        total = cfg.distill_iterations + cfg.warmup_iterations + cfg.ppo_iterations
        self.bar = progress_bar(total=total, unit="it", desc=f"distill {cfg.task}",
                                disable=not progress)

    # -- stage algorithms -----------------------------------------------------------------
    def _aux(self) -> dict:
        return {"aux_loss_fn": self.aux_fn, "aux_weight": self.cfg.aux_weight,
                "phase_names": self.phases}

    def make_stage(self, stage: str):
        cfg, env, n, t = self.cfg, self.env, self.cfg.num_envs, self.cfg.num_steps_per_env
        if stage == "distill":
            storage = RolloutStorage("distillation", n, t, self.obs, [env.num_actions])
            return PhaseDistillation(self.student, self.teacher, storage,
                                     num_learning_epochs=cfg.distill_epochs,
                                     gradient_length=cfg.gradient_length,
                                     learning_rate=cfg.distill_learning_rate,
                                     max_grad_norm=cfg.distill_max_grad_norm, **self._aux())
        obs = with_teacher_group(self.obs, torch.zeros(n, env.num_actions))
        storage = RolloutStorage("rl", n, t, obs, [env.num_actions])
        cls = CriticWarmup if stage == "warmup" else RegularizedPPO
        return cls(self.student, self.critic, storage, teacher=self.teacher, bc=cfg.bc,
                   value_weight_clip=cfg.value_weight_clip, **self._aux(),
                   **to_data(cfg.ppo))

    # -- loop -----------------------------------------------------------------------------
    def run_stage(self, stage: str, iterations: int) -> None:
        if iterations == 0:
            return
        alg = self.make_stage(stage)
        alg.train_mode()
        obs = self.env.get_observations()
        for k in range(iterations):
            start = time.time()
            with torch.inference_mode():
                for _ in range(self.cfg.num_steps_per_env):
                    actions = alg.act(obs)
                    obs, rewards, dones, extras = self.env.step(actions)
                    alg.process_env_step(obs, rewards, dones, extras)
                    self.episodes.step(rewards, dones)
                alg.compute_returns(obs)
            losses = alg.update()
            self.env_steps += self.cfg.num_steps_per_env * self.cfg.num_envs
            self.log(stage, losses, time.time() - start)
            last = k == iterations - 1
            if last or (self.iteration + 1) % self.cfg.save_interval == 0:
                self.save(alg, stage)
            self.iteration += 1

    def log(self, stage: str, losses: dict, seconds: float) -> None:
        reward, length = self.episodes.means()
        row = {"iteration": self.iteration, "stage": stage, "env_steps": self.env_steps,
               "mean_reward": reward, "mean_episode_length": length,
               "env_steps_per_s": self.cfg.num_steps_per_env * self.cfg.num_envs
               / max(seconds, 1e-9)}
        row.update({k: float(v) for k, v in losses.items()})
        self.rows.append(row)
        write_curve(self.run_dir / "curve.csv", self.rows, fields=None)
        # Postfix first: the line or frame the update draws shows this iteration's numbers.
        self.bar.set_postfix(stage=stage, bc=f"{row.get('bc', float('nan')):.3g}",
                             reward=f"{reward:.2f}", refresh=False)
        self.bar.update(1)

    def save(self, alg, stage: str) -> pathlib.Path:
        state = alg.save()
        state.update(student_state_dict=self.student.state_dict(), stage=stage,
                     iter=self.iteration, config=to_data(self.cfg),
                     phases=list(self.phases))
        path = self.run_dir / f"model_{self.iteration}.pt"
        torch.save(state, path)
        return path


def distill(cfg: DistillConfig, runs_root: pathlib.Path = pathlib.Path("runs"),
            progress: bool = True, teacher: PhaseTeacher | None = None,
            on_finish=None) -> dict:
    """Run stages i-iii (``*_iterations`` each; 0 skips a stage) and return a summary.

    ``teacher`` replaces the teachers of ``cfg.teachers`` (tests). Writes into a new run
    folder under ``runs_root``. ``on_finish(run) -> dict`` runs on the finished
    :class:`DistillRun` (the CLI exports the student with it: core does not know the
    export formats of the student's package); its result joins the summary.
    """
    seed_everything(cfg.seed)
    # Env, teachers and student first: a bad teacher fails before any folder is made.
    run = DistillRun(cfg, progress=progress, teacher=teacher)
    run_dir = run.run_dir = new_run_dir(pathlib.Path(runs_root), f"distill_{cfg.task}")
    save_yaml(cfg, run_dir / "config.yaml")
    for stage, n in zip(STAGES, (cfg.distill_iterations, cfg.warmup_iterations,
                                 cfg.ppo_iterations), strict=True):
        run.run_stage(stage, n)
    run.bar.close()
    summary = {"run_dir": str(run_dir), "iterations": len(run.rows),
               "last": run.rows[-1] if run.rows else {},
               "checkpoint": str(latest_checkpoint(run_dir)),
               "curve": str(run_dir / "curve.csv"), "phases": list(run.phases)}
    if on_finish is not None:
        summary.update(on_finish(run) or {})
    return summary
