"""Teacher PPO throughput late in a run: the curve/terms CSVs appended vs rewritten (issue 20).

Candidate: one ``sparsetrav train`` PPO iteration (256 envs) of a run that has
already logged ``PRIOR_ROWS`` iterations, its ``curve.csv`` and ``terms.csv``
appended a row each (:class:`~sparsetrav.core.learn.csv_log.AppendedCsv`, what
training does). Reference, in the same run and on the same runner, rounds
interleaved: the same iteration with both files rewritten in full every
iteration, which is what training did before the appended files (5.9 % of a
256-env brachiate iteration by iteration 4000). The ratio is the throughput the
appended files give back; the files must hold the same rows either way.
"""

from __future__ import annotations

import contextlib
import io
import tempfile

import pytest
import torch

from sparsetrav.core.bench import interleaved
from sparsetrav.core.env.factory import make_env
from sparsetrav.core.learn.csv_log import AppendedCsv
from sparsetrav.core.learn.curve_runner import CurveRunner, read_curve, write_curve
from sparsetrav.core.learn.train_config import TrainConfig

NUM_ENVS = 256
NTHREAD = 1
PRIOR_ROWS = 4000  # iterations already logged (the committed teachers' runs: 2.1k-4.4k)


class _RewrittenCsv:
    """The file rewritten whole on every sync (the writer before AppendedCsv)."""

    def __init__(self, path, fields):
        self.path, self.fields = path, fields

    def sync(self, rows):
        write_curve(self.path, rows, self.fields)


@pytest.mark.benchmark(group="training")
@pytest.mark.parametrize("task", ["brachiate"])
def test_ppo_iteration_late_in_a_run_with_appended_logs(benchmark, task):
    cfg = TrainConfig(task=task, num_envs=NUM_ENVS, iterations=1, save_interval=10**6)
    env = make_env(task, NUM_ENVS, [f"task.{o}" for o in cfg.task_overrides]
                   + [f"env.sim.nthread={NTHREAD}"])
    runner = CurveRunner(env, cfg.rsl_rl(), log_dir=tempfile.mkdtemp(prefix="bench-logs-"),
                         iterations=10**6, progress=False)
    runner.logger.init_logging_writer = lambda: None  # no TensorBoard, no end-of-call save
    runner.logger.writer = None
    logger = runner.logger
    with contextlib.redirect_stdout(io.StringIO()):
        runner.learn(num_learning_iterations=1)  # one real row of each file to copy
    curve, terms = logger.rows[-1], logger.term_rows[-1]
    logger.rows[:] = [{**curve, "iteration": i} for i in range(PRIOR_ROWS)]
    logger.term_rows[:] = [{**terms, "iteration": i} for i in range(PRIOR_ROWS)]
    appended = (logger.curve_csv, logger.terms_csv)
    rewritten = (_RewrittenCsv(logger.curve_path, appended[0].fixed_fields),
                 _RewrittenCsv(logger.terms_path, None))
    for writer in appended:
        writer.sync(logger.rows if writer is appended[0] else logger.term_rows)

    def use(writers):
        logger.curve_csv, logger.terms_csv = writers
        if writers is appended:  # the files hold exactly the rows the rewrite wrote
            for writer, rows in zip(appended, (logger.rows, logger.term_rows), strict=True):
                writer.count, writer.last = len(rows), rows[-1]

    def iteration():
        with contextlib.redirect_stdout(io.StringIO()):
            runner.learn(num_learning_iterations=1)

    rate = interleaved(benchmark, iteration, iteration, NUM_ENVS * cfg.num_steps_per_env,
                       "env-steps/s",
                       f"{task} PPO iteration with curve/terms rewritten whole "
                       f"({PRIOR_ROWS}+ rows), {NUM_ENVS} envs, {NTHREAD} thread",
                       setup_reference=lambda: use(rewritten),
                       setup_candidate=lambda: use(appended), rounds=4,
                       prior_rows=PRIOR_ROWS)
    # Both writers kept the same rows on disk (the rewrite re-based the appender's file).
    for path, rows in ((logger.curve_path, logger.rows), (logger.terms_path, logger.term_rows)):
        assert [r["iteration"] for r in read_curve(path)] == [r["iteration"] for r in rows]
    assert rate > 0 and torch.isfinite(torch.tensor(rate))
    assert isinstance(appended[0], AppendedCsv)
