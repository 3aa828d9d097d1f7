# Two commands for a new user: `make demo` and `make test`. Every target creates
# .venv on first use and installs requirements.lock (every package pinned), then the
# project's packages editable without dependencies; later runs skip that unless the lock,
# the local package list or a pyproject file changed. `make lock` re-resolves the lock
# from requirements-dev.in; `make test-latest` runs the suite on the newest versions the
# ranges allow (a scratch venv, not CI).

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
export MUJOCO_GL ?= egl
# mujoco_warp's compiled kernels (warp CPU device): ~95 CPU-s to build, reused by the next
# `make test` (kept with the venv, so `make clean` drops it; a fresh clone pays it once).
export WARP_CACHE_PATH ?= $(CURDIR)/$(VENV)/warp-cache

INSTALL_INPUTS := requirements.lock requirements-local.txt $(wildcard packages/*/pyproject.toml) cli/pyproject.toml \
                  $(wildcard tests/plugins/*/pyproject.toml)

.PHONY: demo test test-warp test-latest lock bench lint format clean help

help:
	@echo "make demo   - set up .venv and run the main job on built-in defaults"
	@echo "make test   - set up .venv and run the whole test suite (warp backend included)"
	@echo "make test-warp - only the warp backend tests (warp CPU device)"
	@echo "make lock   - re-resolve requirements.lock from requirements-dev.in (then run make test)"
	@echo "make test-latest - the suite in .venv-latest on the newest versions the ranges allow"
	@echo "make bench  - run the benchmark suite (ratios against same-run references)"
	@echo "make lint   - ruff"

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python $(INSTALL_INPUTS)
	$(BIN)/python -m pip install --quiet --upgrade "pip>=24"
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps -r requirements-local.txt
	$(BIN)/python -m pip check
	@touch $(STAMP)

demo: $(STAMP)
	$(BIN)/sparsetrav demo --out outputs/demo

# The default pytest run leaves out `benchmark` and `warp`; `make test` adds the warp tests
# (docs/warp_backend.md, "CI"). SPARSETRAV_REQUIRE_WARP: where the warp extra installs
# mujoco-warp, a failing `import mujoco_warp` is an error, not a skip (tests/conftest.py).
test: $(STAMP)
	SPARSETRAV_REQUIRE_WARP=1 $(BIN)/python -m pytest -q -rs -m 'not benchmark'

test-warp: $(STAMP)
	SPARSETRAV_REQUIRE_WARP=1 $(BIN)/python -m pytest -q -rs -m warp

lock: $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade "pip>=24"
	$(BIN)/python scripts/lock_requirements.py --inputs requirements-dev.in --out requirements.lock

# Not in CI: an upstream release that breaks the project shows up here as a failing command.
# The lock check is off in this venv (it differs from the lock by design).
LATEST := .venv-latest
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade "pip>=24"
	$(LATEST)/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager -r requirements-dev.in
	@echo "versions other than the lock's (lock -> newest allowed):"
	$(LATEST)/bin/python scripts/lock_requirements.py --diff --out requirements.lock
	SPARSETRAV_LOCK_CHECK=0 SPARSETRAV_REQUIRE_WARP=1 WARP_CACHE_PATH=$(CURDIR)/$(LATEST)/warp-cache \
	  $(LATEST)/bin/python -m pytest -q -rs -m 'not benchmark'

bench: $(STAMP)
	$(BIN)/python -m sparsetrav.core.bench.run --save-dir .benchmarks

lint: $(STAMP)
	$(BIN)/ruff check .

format: $(STAMP)
	$(BIN)/ruff format .

clean:
	rm -rf $(VENV) $(LATEST) outputs .benchmarks .pytest_cache

# Further targets, one file per concern (mk/gpu.mk: the GPU bundle).
-include mk/*.mk
