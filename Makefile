# Two entry points (README quick start): `make run` and `make test`.
# Each creates .venv on first use; torch is pinned to the CPU build these machines carry.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q "torch==2.13.0"
	$(BIN)/python -m pip install -q -e ".[train,test,ray,inspect]"
	touch $(STAMP)

.PHONY: setup run test lint wheel bench
setup: $(STAMP)

run: $(STAMP)
	$(BIN)/saytap-eval run --interface ours

test: $(STAMP)
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

# The wheel users install (dist/saytap_eval-*.whl); it carries prompts, commands, controller and recordings.
wheel: $(STAMP)
	rm -rf build
	$(BIN)/python -m pip wheel -q --no-deps --no-build-isolation -w dist .

bench: $(STAMP)
	$(BIN)/python bench/harness_bench.py
	$(BIN)/python bench/sim_bench.py
