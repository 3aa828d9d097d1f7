# The GPU check (issue 23, docs/warp_backend.md "The GPU check"): everything a short GPU
# window needs, built here.
#   make gpu-bundle        wheels for the GPU machine's Python 3.12 (versions from
#                          requirements.lock, torch and the image's packages left out), staged,
#                          xz-packed and cut into parts that fit one device call each;
#                          prints build/gpu-bundle/PLAN.md, the device calls to make
#   make gpu-bundle-check  the built parts stashed, checked, unpacked and imported under a
#                          Python 3.12 here, one mujoco_warp step on warp's CPU device
#   make gpu-plan          PLAN.md again, for the working tree as it is now
#   make gpu-rehearsal     scripts/gpu_check.sh on warp's CPU device (the `warp` test)
# Outputs stay under build/ (ignored); nothing here is committed.

GPU_BUNDLE ?= build/gpu-bundle
GPU_BUNDLE_ARGS ?=
PYTHON312 ?= $(firstword $(wildcard $(HOME)/.pyenv/versions/3.12*/bin/python3.12) $(shell command -v python3.12))

.PHONY: gpu-bundle gpu-bundle-check gpu-plan gpu-rehearsal

gpu-bundle: $(STAMP)
	$(BIN)/python scripts/gpu_bundle.py build --out $(GPU_BUNDLE) $(GPU_BUNDLE_ARGS)

gpu-bundle-check: gpu-bundle
	@test -n "$(PYTHON312)" || { echo "gpu-bundle-check: no python3.12 found (set PYTHON312=)"; exit 2; }
	$(PYTHON312) scripts/gpu_bundle_selftest.py --out $(GPU_BUNDLE)

gpu-plan: $(STAMP)
	$(BIN)/python scripts/gpu_bundle.py plan --out $(GPU_BUNDLE)

gpu-rehearsal: $(STAMP)
	SPARSETRAV_REQUIRE_WARP=1 $(BIN)/python -m pytest -q -rs -m warp tests/core/test_gpu_check_rehearsal.py
