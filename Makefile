# Two commands for a new user: `make demo` and `make test`. Every target creates
# .venv on first use and installs all packages editable; later runs skip that
# unless a requirements or pyproject file changed.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
export MUJOCO_GL ?= egl
# mujoco_warp's compiled kernels (warp CPU device): ~95 CPU-s to build, reused by the next
# `make test` (kept with the venv, so `make clean` drops it; a fresh clone pays it once).
export WARP_CACHE_PATH ?= $(CURDIR)/$(VENV)/warp-cache

INSTALL_INPUTS := requirements-dev.txt $(wildcard packages/*/pyproject.toml) cli/pyproject.toml \
                  $(wildcard tests/plugins/*/pyproject.toml)

.PHONY: demo test test-warp bench lint format clean help

help:
	@echo "make demo   - set up .venv and run the main job on built-in defaults"
	@echo "make test   - set up .venv and run the whole test suite (warp backend included)"
	@echo "make test-warp - only the warp backend tests (warp CPU device)"
	@echo "make bench  - run the benchmark suite (ratios against same-run references)"
	@echo "make lint   - ruff"

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python $(INSTALL_INPUTS)
	$(BIN)/python -m pip install --quiet --upgrade "pip>=24"
	$(BIN)/python -m pip install --quiet -r requirements-dev.txt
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

bench: $(STAMP)
	$(BIN)/python -m sparsetrav.core.bench.run --save-dir .benchmarks

lint: $(STAMP)
	$(BIN)/ruff check .

format: $(STAMP)
	$(BIN)/ruff format .

clean:
	rm -rf $(VENV) outputs .benchmarks .pytest_cache
