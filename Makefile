# Each target creates the virtual environment on first use (python3 -m venv + pip).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# Two stamps: what the walk needs (the package and its run-time dependencies) and, on top of it,
# the test, lint and oracle tools (pytest, ruff, mypy, Pinocchio, MuJoCo: about 1.2 GB). Both pinned
# to constraints.txt, so that a fresh clone tests against what the suite last passed on.
RUN_STAMP := $(VENV)/.installed-run
STAMP := $(VENV)/.installed

.PHONY: walk check test lint bench regenerate clean

$(RUN_STAMP): pyproject.toml setup.py constraints.txt src/sagittal/model/_generated/_ckernels.c
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c constraints.txt -e .
	touch $(RUN_STAMP)

$(STAMP): $(RUN_STAMP)
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[test]"
	touch $(STAMP)

## The main job on built-in defaults: the closed-loop walk, 10 cycles, into out/walk.
walk: $(RUN_STAMP)
	$(BIN)/sagittal walk

## Live verification of both dynamic models against Pinocchio and MuJoCo.
check: $(STAMP)
	$(BIN)/sagittal check

## The whole test suite: lint, types, tests.
test: $(STAMP) lint
	$(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_dynamics.py
	$(BIN)/python benchmarks/bench_plant.py
	$(BIN)/python benchmarks/bench_closed_loop.py
	$(BIN)/python benchmarks/bench_sweep.py

## Regenerate the committed kernels from the symbolic models, then rebuild the C extension.
regenerate: $(STAMP)
	$(BIN)/python scripts/regenerate_kernels.py
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(RUN_STAMP) $(STAMP)

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache build
	find src -name '*.so' -delete
