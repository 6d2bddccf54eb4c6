# Two commands on a fresh machine: `make demo` (install + the whole pipeline, ~10 min on 2 cores) and
# `make test` (install + the test suite). torch==2.13.0 goes in first so pip takes the CPU build; the warp
# and ray extras are installed too, so the CPU-Warp parity tests and the Ray study tests run in CI.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0
	$(BIN)/pip install -q -e ".[dev,warp,ray]"
	touch $(STAMP)

.PHONY: install demo test test-slow lint bench
install: $(STAMP)

demo: $(STAMP)
	MUJOCO_GL=egl $(BIN)/metaloco demo --out demo

test: $(STAMP)
	MUJOCO_GL=egl $(BIN)/python -m pytest -q

test-slow: $(STAMP)
	MUJOCO_GL=egl $(BIN)/python -m pytest -q -m slow

lint: $(STAMP)
	$(BIN)/ruff check metaloco tests benchmarks

bench: $(STAMP)
	$(BIN)/metaloco bench env
	$(BIN)/metaloco bench train --preset laptop --arch gru --iterations 5
