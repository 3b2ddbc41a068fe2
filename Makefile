# Course module: SPH density estimation in 1D.
#   make lab    - JupyterLab on notebooks/ (builds .venv from environment.txt first)
#   make test   - the whole test suite (library, CLI, style)
#   make run    - the exercise from the command line: results/sph_density_n100.{txt,png}
#   make bench  - benchmarks/bench_density.py (prints tables, saves a plot)
# .venv is (re)built whenever environment.txt or pyproject.toml is newer than it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 8888

.PHONY: lab test run bench clean

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --disable-pip-version-check -q -r environment.txt
	@touch $@

lab: $(STAMP)
	$(BIN)/jupyter lab --notebook-dir=notebooks --port=$(PORT)

test: $(STAMP)
	$(BIN)/python -m pytest

run: $(STAMP)
	$(BIN)/python -m sph_lib --out results

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_density.py

clean:
	rm -rf $(VENV) results benchmarks/output .pytest_cache .hypothesis
