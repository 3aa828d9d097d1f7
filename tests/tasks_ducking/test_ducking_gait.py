"""The ducking task's opt-in gait terms (sparsetrav.tasks.ducking.gait): off by default,
on by ``--set task.rewards.<name>.weight=W`` and by the ``ducking_walk`` preset, their
air-time state reset with the episode and kept in the exact-resume snapshot."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import torch

from sparsetrav.core.env.factory import make_env
from sparsetrav.core.env.snapshot import restore_env, snapshot_env
from sparsetrav.core.learn.train_config import load_train_config
from sparsetrav.tasks.ducking.ducking import DuckingConfig, DuckingTask
from sparsetrav.tasks.ducking.gait import GAIT_TERMS

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEED = ["task.terrain_variants=8", "task.lidar=false"]
AIR = ["task.rewards.feet_air_time.weight=1.0"]


def test_gait_terms_are_listed_at_weight_zero_and_not_paid():
    cfg = DuckingConfig()
    assert set(GAIT_TERMS) <= set(cfg.rewards)
    assert all(cfg.rewards[name].weight == 0.0 for name in GAIT_TERMS)
    assert not set(GAIT_TERMS) & {t.name for t in DuckingTask(cfg).reward_terms()}
    assert list(cfg.rewards)[-1] == "success"  # the block still ends with the bonus
    env = make_env("ducking", 2, SPEED)
    env.step(torch.zeros(2, env.num_actions))
    assert not set(GAIT_TERMS) & set(env.rewards.names)
    assert env.task.air_time_state.air_time is None  # off: no state kept, none snapshotted
    assert snapshot_env(env)["objects"]["task.air_time_state.air_time"] is None


def test_a_set_weight_turns_a_term_on_and_its_state_restarts_with_the_episode():
    env = make_env("ducking", 2, [*SPEED, *AIR, "task.rewards.feet_slip=-0.1"])
    assert {"feet_air_time", "feet_slip"} <= set(env.rewards.names)
    for _ in range(3):
        env.step(torch.zeros(2, env.num_actions))
    state = env.task.air_time_state.air_time
    assert state.shape == (2, len(env.ids.foot_bodies))
    state[:] = 5.0  # as if both feet had been up for 5 s
    env._reset(torch.tensor([0]))  # env 0 starts a new episode (what an ended one does)
    env.step(torch.zeros(2, env.num_actions))
    air = env.task.air_time_state.air_time
    assert torch.all(air[0] <= env.dt + 1e-12)  # restarted: at most this step's dt
    # env 1 carried on: a loaded foot was paid its 5 s (− 0.5 s) and cleared, a foot in
    # the air counts on.
    assert torch.all((air[1] == 0.0) | torch.isclose(air[1], torch.tensor(5.0 + env.dt,
                                                               dtype=air.dtype)))


def test_the_air_time_state_resumes_exactly_from_a_snapshot():
    overrides = [*SPEED, *AIR, "env.seed=3"]
    gen = torch.Generator().manual_seed(0)
    actions = [0.5 * torch.randn(2, 23, generator=gen) for _ in range(16)]
    first = make_env("ducking", 2, overrides)
    for a in actions[:10]:
        first.step(a)
    snap = snapshot_env(first)
    assert snap["objects"]["task.air_time_state.air_time"] is not None
    want = []
    for a in actions[10:]:
        first.step(a)
        want.append(first.rewards.step_terms.clone())
    # A foot is up at the snapshot and lands after it: a lost state would pay otherwise.
    assert snap["objects"]["task.air_time_state.air_time"].any()
    column = first.rewards.names.index("feet_air_time")
    assert any(w[:, column].any() for w in want)
    second = make_env("ducking", 2, overrides)
    restore_env(second, snap)
    for a, w in zip(actions[10:], want, strict=True):
        second.step(a)
        assert torch.equal(second.rewards.step_terms, w)
    assert torch.equal(second.task.air_time_state.air_time, first.task.air_time_state.air_time)


def test_rollout_prints_a_gait_term_set_on_the_command_line(tmp_path):
    cmd = [str(pathlib.Path(sys.executable).with_name("sparsetrav")), "env", "rollout",
           "ducking", "--num-envs", "2", "--steps", "20", "--out", str(tmp_path),
           "--set", "task.rewards.base_orientation.weight=-1", "--set", "task.terrain_variants=8"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=True).stdout
    lines = [line.split() for line in out.splitlines()]
    assert any(parts[:1] == ["base_orientation"] for parts in lines), out
    assert not any(parts[:1] == ["feet_air_time"] for parts in lines), out  # still off


def test_the_walk_preset_loads_and_builds_an_env_paying_the_gait_terms():
    cfg = load_train_config(ROOT / "configs" / "train" / "ducking_walk.yaml", "ducking")
    env = make_env("ducking", 2, [*cfg.env_overrides_for_make_env(), "task.terrain_variants=8"])
    tc = env.task.config
    weights = {name: tc.rewards[name].weight for name in GAIT_TERMS}
    assert weights == {"feet_air_time": 5.0, "feet_slip": -0.1, "base_orientation": -1.0,
                       "base_height": -10.0, "single_stance": 0.25, "flight": 0.0}
    assert [n for n in env.rewards.names if n in GAIT_TERMS] == [
        "feet_air_time", "feet_slip", "base_orientation", "base_height", "single_stance"]
    # C's falls bundle.
    assert tc.balance_assist.fade_rule == "falls" and tc.end_on_success and not tc.lidar
    assert tc.rewards["success"].weight == 200.0 and env.env_cfg.curriculum.rule == "windowed"
    assert cfg.exploration.std_max == 0.6
    for _ in range(3):
        env.step(torch.zeros(2, env.num_actions))
    assert env.task.air_time_state.air_time is not None
    assert torch.isfinite(env.rewards.episode_sums).all()
