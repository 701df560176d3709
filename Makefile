# `make demo` and `make test` work on a fresh machine: each creates .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

CONTROLLERS := pid,lsm,lsm-bl,ntsm,ntsm-bl,2tsm,2tsm-thesis
CI_EVAL := $(BIN)/wheelchair-gym evaluate --controller $(CONTROLLERS) --suite ci --workers 2

.PHONY: demo test gate baselines bench lint readme readme-check clean clean-cache

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt torch==2.13.0
	$(BIN)/pip install --quiet -c constraints.txt -e ".[rl,dev,video,ray]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/wheelchair-gym compare --suite quick --out reports/quick --workers 2

test: $(STAMP)
	$(BIN)/ruff check wheelchair_gym tests benchmarks tools
	$(BIN)/python -m pytest
	$(MAKE) gate

# The CI gate: the analytic controllers on the ci suite against the committed baseline.
gate: $(STAMP)
	rm -rf reports/ci
	$(CI_EVAL) --out reports/ci
	$(BIN)/wheelchair-gym gate --report reports/ci/report.json --baseline baselines/ci.json

# Regenerate the baseline after a deliberate change of behaviour (commit it with the change).
baselines: $(STAMP)
	rm -rf reports/ci
	$(CI_EVAL) --out reports/ci
	cp reports/ci/report.json baselines/ci.json

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_control.py
	$(BIN)/python benchmarks/bench_plant.py
	$(BIN)/python benchmarks/bench_envs.py
	$(BIN)/python benchmarks/bench_real_plant.py
	$(BIN)/python benchmarks/bench_suite.py
	$(BIN)/python benchmarks/bench_ray.py
	$(BIN)/python benchmarks/bench_training.py
	$(BIN)/python benchmarks/profile_env.py

lint: $(STAMP)
	$(BIN)/ruff check wheelchair_gym tests benchmarks tools
	$(BIN)/ruff format --check wheelchair_gym tests benchmarks tools

# The result tables of README.md and docs/ marked with the command that printed them.
DOC_TABLES := README.md docs/pybullet.md

readme: $(STAMP)
	for f in $(DOC_TABLES); do $(BIN)/python tools/readme_tables.py --write --readme $$f || exit 1; done

readme-check: $(STAMP)
	for f in $(DOC_TABLES); do $(BIN)/python tools/readme_tables.py --check --readme $$f || exit 1; done

clean: clean-cache
	rm -rf $(VENV) reports .pytest_cache

# The compiled kernels, in the tree and under $NUMBA_CACHE_DIR when set; .venv stays
# (docs/architecture.md, "The compiled-kernel cache").
clean-cache:
	rm -rf wheelchair_gym/__pycache__/kernels $(if $(NUMBA_CACHE_DIR),"$(NUMBA_CACHE_DIR)/wheelchair_gym")
	find wheelchair_gym -name '*.nbi' -delete -o -name '*.nbc' -delete
