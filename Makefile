# Course module: SPH density estimation in 1D.
#   make lab    - JupyterLab on notebooks/ (builds .venv from environment.txt first)
#   make test   - the whole test suite (library, CLI, style)
#   make run    - the exercise from the command line: results/sph_density_n100.{txt,png}
#   make notebooks - re-execute notebooks/ in place, top to bottom, fresh python3 kernel
#   make student   - the student edition in student/: solutions stubbed, outputs cleared
#   make bench  - benchmarks (print tables, save plots)
# .venv is (re)built whenever environment.txt or pyproject.toml is newer than it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 8888

.PHONY: lab test run bench notebooks student clean

NOTEBOOKS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))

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
	$(BIN)/python benchmarks/bench_widgets.py

notebooks: $(STAMP)
	$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
		--ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=120 $(NOTEBOOKS)

student: $(STAMP)
	$(BIN)/python -m sph_lib.editions notebooks student

clean:
	rm -rf $(VENV) results student notebooks/results benchmarks/output .pytest_cache .hypothesis
