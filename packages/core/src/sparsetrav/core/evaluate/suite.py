"""``sparsetrav evaluate POLICY --suite sim2sim``: the paper's sim-to-sim tables.

Two parts, each a set of fixed configurations run under the
:class:`~sparsetrav.core.evaluate.profile.ValidationProfile`, ``trials`` envs
per configuration (one trial = one env's first episode):

* ``traverse`` (the combined policy, paper's table "Evaluation of the combined
  perceptive student"): rung height h in ``heights`` (1.65 … 1.90 m) at spacing
  s = 0.35 m; Up / Brach / Down / Full per
  :mod:`~sparsetrav.core.evaluate.scoring`.
* ``ducking`` (the ducking policy): one cylindrical bar per env, diameter in
  ``diameters`` (0.01 … 0.05 m) × clearance in ``clearances`` (1.1 … 1.5 m);
  success = goal reached without touching the bar.

The policy is anything with ``reset(num_envs)`` and ``act(obs) -> actions``
(:class:`sparsetrav.core.policy.Policy`). An exported policy's metadata is
checked against each env it runs in and picks its part from ``metadata.task``.
"""

from __future__ import annotations

import dataclasses
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from sparsetrav.core.config import apply_overrides
from sparsetrav.core.config.sections import apply_run_overrides, check_section
from sparsetrav.core.env.vec_env import EnvConfig, SparsetravEnv
from sparsetrav.core.evaluate.profile import ValidationProfile
from sparsetrav.core.evaluate.scoring import (
    DOWN_HOLD_S,
    UP_HOLD_S,
    DuckingScorer,
    TraverseScorer,
)
from sparsetrav.core.plugins import Registry, get_registry

PARTS = ("traverse", "ducking")
PAPER_HEIGHTS = (1.65, 1.70, 1.75, 1.80, 1.85, 1.90)


@dataclass(frozen=True)
class Sim2SimConfig:
    """What the suite runs; lengths in m, times in s."""

    profile: ValidationProfile = field(default_factory=ValidationProfile)
    trials: int = 10
    """Envs (trials) per configuration (paper: 10)."""
    parts: tuple[str, ...] = PARTS
    heights: tuple[float, ...] = PAPER_HEIGHTS
    """First-rung heights h of the traverse table [m]."""
    spacing: float = 0.35
    """Bar spacing s of the traverse table [m]."""
    traverse_task: str = "traverse"
    traverse_episode_s: float | None = None
    """Episode length [s]; None keeps the task's (20 s)."""
    up_hold_s: float = UP_HOLD_S
    down_hold_s: float = DOWN_HOLD_S
    ducking_task: str = "ducking"
    diameters: tuple[float, ...] = (0.01, 0.02, 0.03, 0.04, 0.05)
    clearances: tuple[float, ...] = (1.1, 1.2, 1.3, 1.4, 1.5)
    min_fit_clearance: float = 1.1
    """Clearances below this are marked not applicable and not run [m]."""
    ducking_episode_s: float | None = None
    terrain_variants: int = 4
    """Ladder / obstacle variants per configuration (radius, width, tilt, clutter, bar yaw
    vary among them; the table's h, s or diameter, clearance do not)."""
    env_overrides: tuple[str, ...] = ()
    """``env.*`` changes of every configuration's EnvConfig, after the profile's."""
    task_overrides: tuple[str, ...] = ()
    """``task.*`` changes of every configuration's task config, after the suite's."""
    lidar: bool = True
    video: bool = False
    """Render one trial (env 0) per configuration as MP4."""

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise ValueError(f"Sim2SimConfig.trials={self.trials}: need at least 1")
        bad = [p for p in self.parts if p not in PARTS]
        if bad:
            raise ValueError(f"Sim2SimConfig.parts={self.parts!r}: unknown {bad}; choose from "
                             f"{PARTS}")


def apply_sim2sim_overrides(cfg: Sim2SimConfig, overrides, registry: Registry | None = None
                            ) -> Sim2SimConfig:
    """``--set`` of the suite: ``env.*`` / ``task.*`` change every configuration's env and
    task (checked against each part's task), any other key is a Sim2SimConfig field."""
    registry = registry or get_registry()
    cfg = apply_run_overrides(cfg, overrides, EnvConfig(), None)
    tasks = {"traverse": cfg.traverse_task, "ducking": cfg.ducking_task}
    for part in cfg.parts:
        check_section(registry.get("task", tasks[part]).default_config(), cfg.task_overrides,
                      "task")
    return cfg


PolicyFactory = Callable[[SparsetravEnv], object]
"""Builds (or returns) the policy for an env; called once per configuration."""


# -- one configuration ----------------------------------------------------------------------


def _hook_post_physics(env: SparsetravEnv, record: Callable[[SparsetravEnv], None]) -> None:
    """Call ``record(env)`` after the task's ``post_physics`` each step.

    Wrapping the instance's method (not subclassing the task) keeps the suite
    task-agnostic; it runs before terminations and auto-reset, so it sees the
    state of the step an episode ends on.
    """
    original = env.task.post_physics

    def hooked(e) -> None:
        original(e)
        record(e)

    env.task.post_physics = hooked


def run_first_episodes(env: SparsetravEnv, policy, record: Callable[[SparsetravEnv, torch.Tensor],
                                                                    None],
                       video_env: int | None = None) -> dict:
    """Step until every env finished its first episode; ``record(env, active)`` every step.

    Returns ``{"steps": int, "qpos": (T, nq) array of ``video_env`` or None}``.
    """
    active = torch.ones(env.num_envs, dtype=torch.bool)
    frames: list[np.ndarray] = []

    def probe(e) -> None:
        record(e, active.clone())
        if video_env is not None and active[video_env]:
            frames.append(e.backend.qpos[video_env].numpy().copy())

    _hook_post_physics(env, probe)
    check = getattr(policy, "metadata", None)
    if check is not None:
        from sparsetrav.core.policy import check_compatible

        check_compatible(check, env)
    policy.reset(env.num_envs)
    obs = env.get_observations()
    steps = 0
    with torch.no_grad():
        while bool(active.any()) and steps < env.max_episode_length + 1:
            obs, _, done, _ = env.step(policy.act(obs))
            active &= ~done
            steps += 1
    return {"steps": steps, "qpos": np.stack(frames) if frames else None}


def _task_config(registry: Registry, name: str, **changes):
    spec = registry.get("task", name)
    cfg = spec.default_config()
    names = {f.name for f in dataclasses.fields(cfg)}
    unknown = [k for k in changes if k not in names]
    if unknown:
        raise ValueError(f"task {name!r} has no config fields {unknown}; the sim2sim suite "
                         "needs a ladder task (traverse) or the ducking task")
    return spec, dataclasses.replace(cfg, **changes)


def build_env(registry: Registry, task: str, cfg: Sim2SimConfig, index: int, **changes
              ) -> SparsetravEnv:
    p = cfg.profile
    spec, task_cfg = _task_config(registry, task, lidar=cfg.lidar,
                                  terrain_variants=cfg.terrain_variants,
                                  **(p.task_changes() if cfg.lidar else {}), **changes)
    task_cfg = apply_overrides(task_cfg, cfg.task_overrides, prefix="task.")
    env_cfg = apply_overrides(p.env_config(cfg.trials, index), cfg.env_overrides, prefix="env.")
    env = SparsetravEnv(spec.factory(task_cfg), env_cfg, registry=registry)
    p.apply_to(env)
    return env


def traverse_configuration(policy_factory: PolicyFactory, cfg: Sim2SimConfig, height: float,
                           index: int, registry: Registry, video_dir: pathlib.Path | None
                           ) -> dict:
    _, base = _task_config(registry, cfg.traverse_task)
    ladder = dataclasses.replace(base.ladder, bar_height=(height, height),
                                 bar_spacing=(cfg.spacing, cfg.spacing))
    extra = {} if cfg.traverse_episode_s is None else {
        "episode_length_s": cfg.traverse_episode_s}
    env = build_env(registry, cfg.traverse_task, cfg, index, ladder=ladder, terrain_levels=1,
                    **extra)
    task = env.task
    for attr in ("contacts", "blocks", "phases"):
        if not hasattr(task, attr):
            raise TypeError(f"task {cfg.traverse_task!r} lacks {attr!r}: the traverse part "
                            "needs the traverse task's phase detector")
    scorer = TraverseScorer(env.num_envs, env.dt, cfg.up_hold_s, cfg.down_hold_s,
                            down_phase=task.phases.index("jump_down"))

    def record(e, active) -> None:
        scorer.update(task.phase(e), task.contacts.hanging,
                      task.blocks["jump_down"].landed_upright(e), active)

    run = run_first_episodes(env, policy_factory(env), record,
                             video_env=0 if video_dir is not None else None)
    out = scorer.outcome()
    result = {"h": height, "s": cfg.spacing, "trials": cfg.trials, **out.rates(),
              "per_trial": out.per_trial(), "steps": run["steps"]}
    if video_dir is not None and run["qpos"] is not None:
        result["video"] = _render(env, run["qpos"], video_dir, f"traverse_h{height:.2f}")
    return result


def ducking_configuration(policy_factory: PolicyFactory, cfg: Sim2SimConfig, diameter: float,
                          clearance: float, index: int, registry: Registry,
                          video_dir: pathlib.Path | None) -> dict:
    head = {"diameter": diameter, "clearance": clearance, "trials": cfg.trials}
    if clearance < cfg.min_fit_clearance:
        return {**head, "applicable": False, "success": None,
                "reason": f"clearance below min_fit_clearance={cfg.min_fit_clearance} m"}
    _, base = _task_config(registry, cfg.ducking_task)
    terrain = dataclasses.replace(base.terrain, count=(1, 1), slat_probability=0.0,
                                  cylinder_diameter=(diameter, diameter),
                                  clearance=(clearance, clearance))
    extra = {} if cfg.ducking_episode_s is None else {"episode_length_s": cfg.ducking_episode_s}
    env = build_env(registry, cfg.ducking_task, cfg, index, terrain=terrain,
                    curriculum_levels=1, **extra)
    task = env.task
    scorer = DuckingScorer(env.num_envs)

    def record(e, active) -> None:
        scorer.update(task.reached, task.touched, active)

    run = run_first_episodes(env, policy_factory(env), record,
                             video_env=0 if video_dir is not None else None)
    result = {**head, "applicable": True, **scorer.summary(), "steps": run["steps"]}
    if video_dir is not None and run["qpos"] is not None:
        result["video"] = _render(env, run["qpos"], video_dir,
                                  f"ducking_d{diameter:.3f}_c{clearance:.2f}")
    return result


def _render(env: SparsetravEnv, qpos: np.ndarray, out_dir: pathlib.Path, stem: str) -> str:
    from sparsetrav.core.render.trace_video import render_qpos_trace

    times = np.arange(len(qpos)) * env.dt
    paths = render_qpos_trace(env.backend.model_of_env(0), times, qpos, out_dir, stem,
                              track_body=int(env.ids.base))
    return str(paths["mp4"])


# -- the suite --------------------------------------------------------------------------------


def run_sim2sim(policy_factory: PolicyFactory, cfg: Sim2SimConfig, out_dir: pathlib.Path | str,
                policy_name: str = "policy", registry: Registry | None = None,
                progress: Callable[[str], None] | None = None) -> dict:
    """Run the configured parts; write JSON, Markdown, PNGs (and MP4s); return the results."""
    from sparsetrav.core.evaluate.report import write_report

    registry = registry or get_registry()
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    video_dir = out / "videos" if cfg.video else None
    say = progress or (lambda _msg: None)
    results: dict = {"suite": "sim2sim", "policy": policy_name,
                     "config": dataclasses.asdict(cfg), "traverse": [], "ducking": []}
    index = 0
    if "traverse" in cfg.parts:
        for h in cfg.heights:
            row = traverse_configuration(policy_factory, cfg, h, index, registry, video_dir)
            index += 1
            results["traverse"].append(row)
            say(f"traverse h={h:.2f} s={cfg.spacing:.2f}: up {row['up']} brach {row['brach']} "
                f"down {row['down']} full {row['full']}")
    if "ducking" in cfg.parts:
        for d in cfg.diameters:
            for c in cfg.clearances:
                row = ducking_configuration(policy_factory, cfg, d, c, index, registry,
                                            video_dir)
                index += 1
                results["ducking"].append(row)
                say(f"ducking d={d:.3f} c={c:.2f}: success {row['success']}")
    results["files"] = write_report(results, out)
    return results
