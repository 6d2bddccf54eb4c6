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

.PHONY: install demo test test-slow lint bench studies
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

# The paper's training-set-size and K studies and a second MLP+history seed, at the laptop budget (12 M samples
# a run, about 35 min each on 2 cores with its evaluation); seed 0 of every variant first. Resumable: run it again
# to continue where it stopped. GRU-32 and K=5 seed 0 are the shipped nominal policy's run, copied in (--reuse).
STUDY := $(BIN)/metaloco study --samples 12000000 --resume --no-progress
studies: $(STAMP)
	$(STUDY) robots --variants gru_32,gru_8 --seeds 1 --reuse metaloco/policies/gru_nominal
	$(STUDY) k --seeds 1 --reuse studies/robots/gru_32_seed0
	$(STUDY) robots --variants gru_32,gru_8 --seeds 2
	$(STUDY) k --seeds 2 --reuse studies/robots/gru_32_seed1
	mkdir -p studies/arch
	$(BIN)/metaloco train --arch mlp_hist --seed 1 --samples 12000000 --no-progress --out studies/arch/mlp_hist_seed1 \
		$$(test -f studies/arch/mlp_hist_seed1/checkpoint.pt && echo --resume)
	test -f studies/arch/mlp_hist_seed1/eval/eval.json || \
		$(BIN)/metaloco eval --policy studies/arch/mlp_hist_seed1/checkpoint.pt --out studies/arch/mlp_hist_seed1/eval
