"""The GPU check: one time-boxed command for a short GPU window (``scripts/gpu_check.sh``).

``python -m sparsetrav.core.bench.gpu OUT --minutes 8.5`` runs, each stage in its
own process with its own time cap (a hang or an out-of-memory in one leaves the
others' figures):

1. ``probe``: versions, the GPU, and the first steps of the task's env on the
   device (the cold kernel compile; CUDA graphs, falling back to none if capture
   fails);
2. ``parity``: the task on the device against the CPU backend, same actions, the
   warp state re-synced to the CPU's every window (the warp-CPU parity test's
   settings and bound, :mod:`.parity`);
3. ``throughput`` at each env count: env-steps/s stepping alone (random actions)
   and with PPO (rsl-rl iterations of the task's teacher config);
4. ``burst``: the teacher resumed from a committed checkpoint on the device for
   the minutes left, slimmed into ``OUT``.

``OUT`` gets ``gpu_check.json`` (every figure, rewritten after each stage, so a
killed run still returns what it measured), ``gpu_check.log`` and the burst's
``model_<it>.pt``, ``curve.csv``, ``curve.png``, ``terms.csv`` and
``gpu_config.yaml``: seven files, under the device tool's eight.
"""
