"""Teacher PPO throughput as a ratio to stepping the same env alone (issue "Learning").

Candidate: one rsl-rl PPO iteration of ``sparsetrav train`` (rollout of
``num_steps_per_env`` steps with the policy sampling actions, returns, 5
epochs x 4 mini-batches of updates), in env-steps/s. Reference: the same env
stepped for the same number of steps with random actions and no learning,
rounds interleaved. The ratio is the share of wall time training leaves to
simulation (DESIGN's ceiling on 2 cores: ~1.4k/7.3k with lidar and the student).
"""

from __future__ import annotations

import contextlib
import io
import tempfile

import pytest
import torch

from sparsetrav.core.bench import interleaved
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.curve_runner import CurveRunner
from sparsetrav.core.learn.train_config import TrainConfig

NUM_ENVS = 256
NTHREAD = 2


@pytest.mark.benchmark(group="training")
@pytest.mark.parametrize("task", ["jump_up", "brachiate", "ducking"])
def test_teacher_ppo_iteration(benchmark, task):
    cfg = TrainConfig(task=task, num_envs=NUM_ENVS, iterations=1, save_interval=10**6)
    env = make_env(task, NUM_ENVS, [f"task.{o}" for o in cfg.task_overrides]
                   + [f"env.sim.nthread={NTHREAD}"])
    log_dir = tempfile.mkdtemp(prefix="bench-train-")
    runner = CurveRunner(env, cfg.rsl_rl(), log_dir=log_dir, iterations=10**6, progress=False)
    # No TensorBoard writer: learn() then skips its end-of-call checkpoint, which a real
    # run writes only every save_interval iterations.
    runner.logger.init_logging_writer = lambda: None
    runner.logger.writer = None
    gen = torch.Generator().manual_seed(0)
    steps = cfg.num_steps_per_env

    def candidate():
        with contextlib.redirect_stdout(io.StringIO()):
            runner.learn(num_learning_iterations=1)

    def reference():
        # Inference mode, as rsl-rl's rollout: the env's buffers become inference
        # tensors during learn() and may only be updated in place under it.
        with torch.inference_mode():
            for _ in range(steps):
                env.step(0.3 * torch.randn(NUM_ENVS, env.num_actions, generator=gen))

    interleaved(benchmark, candidate, reference, NUM_ENVS * steps, "env-steps/s",
                f"{task} env stepped alone (random actions), {NUM_ENVS} envs, {NTHREAD} threads",
                rounds=4)
