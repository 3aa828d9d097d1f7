#!/usr/bin/env bash
# The GPU check in one command (docs/warp_backend.md, "The GPU check"):
#
#   bash scripts/gpu_check.sh [--bundle PART_DIR] [--minutes M] [--device cuda:0] [ARGS...] OUT
#
# --bundle PART_DIR: the last part of `make gpu-bundle`, carried by this call; it is stashed
# beside the earlier calls' parts, all are checked (SHA-256) and unpacked once into
# build/gpu-site, which goes on PYTHONPATH with the working tree's own packages. Without
# --bundle the current python environment is used as it is (the CPU rehearsal's case).
# Everything after the options goes to `python -m sparsetrav.core.bench.gpu` (see --help);
# everything it writes is under OUT. Exit status: the check's, or 3 if the bundle is not
# complete (the output says which parts to carry again).
set -uo pipefail
cd "$(dirname "$0")/.."

bundle=""
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle) bundle="$2"; shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done

PY="${PYTHON:-python3}"
export PYTHONUNBUFFERED=1
export MUJOCO_GL=disable   # the check renders nothing: no GL libraries needed, none imported
export GIT_PYTHON_REFRESH="${GIT_PYTHON_REFRESH:-quiet}"  # rsl-rl imports GitPython; git may be absent
export WARP_CACHE_PATH="${WARP_CACHE_PATH:-$PWD/build/gpu-warp-cache}"  # kept by a warm machine

if [ -n "$bundle" ]; then
  "$PY" scripts/gpu_bundle.py stash "$bundle" || exit 3
  "$PY" scripts/gpu_bundle.py assemble || exit 3
  eval "$("$PY" scripts/gpu_bundle.py env)" || exit 3
fi
if command -v nvidia-smi >/dev/null 2>&1; then
  nvidia-smi --query-gpu=name,driver_version,memory.used,memory.total --format=csv,noheader
fi
# The project's choice of parity task and burst checkpoint (core names no task); a later
# --task / --checkpoint in ARGS replaces them.
exec "$PY" -m sparsetrav.core.bench.gpu --task brachiate --checkpoint checkpoints/brachiate \
  "${args[@]}"
