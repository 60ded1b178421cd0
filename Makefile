# mountlab: two commands on a fresh machine.
#   make demo   create .venv, install mountlab with plotting, run the bundled example into out/ (ends
#               with the HTML report out/report.html)
#   make test   create .venv, install with test extras, run ruff, mypy and pytest
#   make fuzz   10^4 random mutations of the bundled examples through load and modes (make test runs 2,000)
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
EXAMPLE := examples/park_singh_sec52_hydraulic.yaml

.PHONY: demo test lint bench fuzz clean

$(BIN)/python:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "$(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.demo-installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[plot,report]"
	@touch $@

$(VENV)/.test-installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	@touch $@ $(VENV)/.demo-installed

demo: $(VENV)/.demo-installed
	@mkdir -p out
	$(BIN)/mountlab validate $(EXAMPLE)
	$(BIN)/mountlab modes $(EXAMPLE)
	$(BIN)/mountlab static $(EXAMPLE)
	$(BIN)/mountlab frf $(EXAMPLE) --fmin 0.5 --fmax 100 --points 800 --spacing log \
		--csv out/frf.csv --plot out/frf.png
	$(BIN)/mountlab impulse $(EXAMPLE) --duration 1 --dt 1e-3 --csv out/impulse.csv --plot out/impulse.png
	$(BIN)/mountlab report $(EXAMPLE) -o out/report.html
	@echo "results written to out/frf.csv, out/frf.png, out/impulse.csv and out/impulse.png"
	@echo "report: $(abspath out/report.html)"

lint: $(VENV)/.test-installed
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/ruff format --check src tests benchmarks examples
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -q

# 10^4 mutated examples (the normal run has 2,000); the assertion lists every failing class.
fuzz: $(VENV)/.test-installed
	MOUNTLAB_FUZZ_CASES=10000 $(BIN)/python -m pytest -q tests/test_fuzz.py

bench: $(VENV)/.test-installed
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/python benchmarks/frf.py
	$(BIN)/python benchmarks/time.py
	$(BIN)/python benchmarks/startup.py
	$(BIN)/python benchmarks/load.py
	$(BIN)/python benchmarks/study.py

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
