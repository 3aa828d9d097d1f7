"""The paper's whole pipeline at smoke scale: teachers → distillation → export → evaluation.

``make demo`` runs this on built-in defaults to show every stage working and
every artefact it writes, in minutes on a laptop-class CPU. It is SMOKE SCALE:
each teacher trains for a few PPO iterations, the student distills for a few
more, so the success rates in its tables are those of untrained policies. The
full-scale commands (README, "Full scale") are the same stages with real
budgets.

The students are the registered tasks that declare a distillation recipe and a
suite part (``TaskSpec.student``, ``TaskSpec.suite_part``), in the parts' run
order; their teacher tasks train first, each once.

Export formats belong to the student's package, so the caller passes the
export function (``export_fn(distill_run) -> {"export": folder}``), as the
``distill`` command does.
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
import time
from collections.abc import Callable
from dataclasses import dataclass

from sparsetrav.core.learn.distill.distill_config import DistillConfig
from sparsetrav.core.learn.distill.runner import distill
from sparsetrav.core.learn.teacher import train_teacher
from sparsetrav.core.learn.train_config import TrainConfig
from sparsetrav.core.plugins import Registry, TaskSpec, get_registry

BANNER = ("SMOKE SCALE: every stage ran for a few iterations to show it works and what it "
          "writes; the policies are untrained and their success rates mean nothing. "
          "See the README's 'Full scale' section for the real budgets.")


@dataclass(frozen=True)
class SmokePipelineConfig:
    out: pathlib.Path = pathlib.Path("outputs/demo/pipeline")
    seed: int = 0
    teacher_envs: int = 64
    teacher_iterations: int = 10
    distill_envs: int = 16
    distill_iterations: int = 8
    warmup_iterations: int = 2
    ppo_iterations: int = 4
    steps_per_iteration: int = 16
    terrain_variants: int = 4
    eval_trials: int = 2
    eval_episode_s: float = 4.0
    video: bool = True
    students: tuple[str, ...] = ()
    """Student tasks to run (with their teachers); empty: every declared one."""

    def __post_init__(self) -> None:
        for name in ("teacher_envs", "teacher_iterations", "distill_envs",
                     "distill_iterations", "steps_per_iteration", "eval_trials"):
            if getattr(self, name) < 1:
                raise ValueError(f"SmokePipelineConfig.{name}={getattr(self, name)}: must be >= 1")


def _teacher(cfg: SmokePipelineConfig, task: str, runs: pathlib.Path, progress: bool) -> dict:
    train = TrainConfig(task=task, num_envs=cfg.teacher_envs, iterations=cfg.teacher_iterations,
                        seed=cfg.seed, num_steps_per_env=cfg.steps_per_iteration,
                        save_interval=cfg.teacher_iterations,
                        task_overrides=("lidar=false", f"terrain_variants={cfg.terrain_variants}"))
    return train_teacher(train, runs, progress=progress)


def students(registry: Registry, names: tuple[str, ...] = ()) -> list[TaskSpec]:
    """The student tasks (a recipe and a suite part), in the parts' run order; ValueError
    naming an unknown one and the choices."""
    from sparsetrav.core.evaluate.parts import registered_parts

    every = [spec for spec, _ in registered_parts(registry) if spec.student is not None]
    known = [spec.name for spec in every]
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"SmokePipelineConfig.students: unknown {unknown}; the task plugins "
                         f"declare {known}")
    return [spec for spec in every if not names or spec.name in names]


def _student(cfg: SmokePipelineConfig, spec: TaskSpec, teachers: dict[str, str],
             runs: pathlib.Path, export_fn, progress: bool) -> dict:
    dcfg = DistillConfig(task=spec.name, teachers=teachers, num_envs=cfg.distill_envs,
                         seed=cfg.seed,
                         num_steps_per_env=cfg.steps_per_iteration,
                         gradient_length=min(8, cfg.steps_per_iteration),
                         distill_iterations=cfg.distill_iterations,
                         warmup_iterations=cfg.warmup_iterations,
                         ppo_iterations=cfg.ppo_iterations,
                         aux_centerline=spec.student.aux_centerline,
                         task_overrides=(f"terrain_variants={cfg.terrain_variants}",))
    return distill(dcfg, runs, progress=progress, on_finish=export_fn)


def _evaluate(cfg: SmokePipelineConfig, export: str, spec: TaskSpec, out: pathlib.Path,
              say: Callable[[str], None]) -> dict:
    from sparsetrav.core.evaluate import Sim2SimConfig, resolve_policy, run_sim2sim

    factory, _, name = resolve_policy(export)
    part = spec.suite_part
    suite = Sim2SimConfig(trials=cfg.eval_trials, video=cfg.video, parts=(part.name,),
                          part_overrides=part.smoke_overrides(cfg.eval_episode_s),
                          terrain_variants=1)
    return run_sim2sim(factory, suite, out, name, progress=say)


def run_smoke_pipeline(cfg: SmokePipelineConfig, export_fn: Callable,
                       say: Callable[[str], None] = print, progress: bool = True,
                       registry: Registry | None = None) -> dict:
    """Every stage once; returns (and writes ``pipeline.json`` / ``pipeline.md``) the summary."""
    specs = students(registry or get_registry(), cfg.students)
    out = pathlib.Path(cfg.out)
    runs = out / "runs"
    stages: list[dict] = []

    def stage(name: str, fn):
        start = time.time()
        result = fn()
        stages.append({"stage": name, "seconds": round(time.time() - start, 1), **result})
        say(f"  [{stages[-1]['seconds']:6.1f} s] {name}")
        return result

    teachers: dict[str, str] = {}
    for task in dict.fromkeys(t for spec in specs for t in spec.student.teachers.values()):
        run = stage(f"train teacher {task}", lambda t=task: _summ_train(
            _teacher(cfg, t, runs, progress)))
        teachers[task] = run["run_dir"]
    done = {}
    for spec in specs:
        given = {phase: teachers[t] for phase, t in spec.student.teachers.items()}
        done[spec.name] = stage(f"distill + export student {spec.name}",
                                lambda s=spec, g=given: _summ_distill(
                                    _student(cfg, s, g, runs, export_fn, progress)))
    evals = {}
    for spec in specs:
        part = spec.suite_part.name
        evals[spec.name] = stage(f"evaluate sim2sim {part}", lambda s=spec, p=part: (
            _summ_eval(_evaluate(cfg, done[s.name]["export"], s, out / "eval" / p, say))))
    summary = {"scale": "smoke", "note": BANNER, "config": _plain(cfg), "stages": stages,
               "teachers": teachers, "students": done, "evaluation": evals}
    (out / "pipeline.json").write_text(json.dumps(summary, indent=1))
    (out / "pipeline.md").write_text(markdown(summary))
    return summary


def _plain(cfg: SmokePipelineConfig) -> dict:
    return {k: str(v) if isinstance(v, pathlib.Path) else v
            for k, v in dataclasses.asdict(cfg).items()}


def _summ_train(s: dict) -> dict:
    last = s["last"]
    return {"run_dir": s["run_dir"], "checkpoint": s["checkpoint"], "curve": s["curve_png"],
            "env_steps": last.get("env_steps"), "mean_reward": last.get("mean_reward"),
            "env_steps_per_s": last.get("env_steps_per_s")}


def _summ_distill(s: dict) -> dict:
    last = s["last"]
    return {"run_dir": s["run_dir"], "export": s.get("export"), "curve": s["curve"],
            "bc": {p: last.get(f"bc_{p}") for p in s["phases"]}}


def _summ_eval(results: dict) -> dict:
    return {"files": {k: str(v) for k, v in results["files"].items()},
            **{part: results[part] for part in results["settings"]}}


def markdown(summary: dict) -> str:
    lines = ["# sparsetrav pipeline (smoke scale)", "", f"> {summary['note']}", "",
             "| stage | seconds | artefacts |", "|---|---|---|"]
    for s in summary["stages"]:
        files = [s.get(k) for k in ("checkpoint", "curve", "export") if s.get(k)]
        files += list(s.get("files", {}).values())
        lines.append(f"| {s['stage']} | {s['seconds']} | "
                     + "<br>".join(f"`{f}`" for f in files) + " |")
    for task, ev in summary["evaluation"].items():
        table = ev["files"].get("markdown")
        if table:
            lines += ["", f"## {task}: sim2sim table", "",
                      pathlib.Path(table).read_text().strip()]
    return "\n".join(lines) + "\n"
