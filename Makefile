# Course module: SPH density estimation in 1D.
#   make lab    - a student's JupyterLab on student/, the student edition (made the first time,
#                 new lessons added later; a notebook you changed is never overwritten)
#   make instructor-lab - JupyterLab on notebooks/, the instructor edition with the solutions
#   make test   - the whole test suite: library, CLI, style, strict nbval on every lesson,
#                 editions, reports in a browser, grading, the hub (each lesson executed once);
#                 two pytest sessions at once, the lessons' and the rest (tests/two_sessions.py)
#   make test-fast - the inner loop (under a minute): everything but the tests marked
#                 notebook, browser, nbgrader or hub (see pyproject.toml's markers)
#   make run    - the exercise from the command line: results/sph_density_n100.{txt,png}
#   make notebooks - re-execute notebooks/ in place, top to bottom, fresh python3 kernel
#   make student   - the student edition in student/: solutions stubbed, outputs cleared;
#                    refuses to overwrite a notebook you changed (FORCE=1: back it up, replace)
#   make stamp     - nbgrader metadata and collapsed players in notebooks/, from the markers
#   make report    - execute the notebooks, write offline HTML reports to reports/ (+ index.html)
#                    (a student: make report NOTEBOOKS=student REPORTS=handin ALLOW_ERRORS=1)
#   make app       - the density explorer as a page without code (voila), for a projector
#   make release   - the student release in release/ (RELEASE=... elsewhere): a git repository
#                    that a hub hands out with nbgitpuller; one commit per release that changes
#   make handin    - handin/<ID>.zip of student/: notebooks and their HTML reports (ID=... or asked)
#   make bench  - benchmarks (print tables, save plots)
#   make hub-env - the course hub's environment in HUB_ENV (/opt/sph-course-hub): environment.txt
#                  in a venv from Debian's python3, the library from this checkout, the proxy
#   make hub    - the course hub on http://127.0.0.1:HUB_PORT/ (8000; as root): JupyterHub, the
#                  proxy, the idle culler; accounts of the groups sph-students / sph-instructors
# .venv is (re)built whenever environment.txt or pyproject.toml is newer than it.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 8888
APP_PORT ?= 8866
NOTEBOOKS ?= notebooks
REPORTS ?= reports
ALLOW_ERRORS ?=
FORCE ?=
RELEASE ?= release
ID ?=
HUB_ENV ?= /opt/sph-course-hub
HUB_PORT ?= 8000
HUB_EXCHANGE ?= /srv/nbgrader/exchange

.PHONY: lab instructor-lab test test-fast run bench notebooks student stamp report app release handin clean hub hub-env

LESSONS := $(sort $(wildcard notebooks/[0-9][0-9]_*.ipynb))

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --disable-pip-version-check -q -r environment.txt
	@$(BIN)/python -c 'from sph_lib.loops import compile_all; \
		print(f"sph_lib: the compiled loops are ready ({compile_all():.1f} s)")'
	@touch $@

# JupyterLab refuses to run as root (containers, CI) unless told; harmless for other users
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)

lab: $(STAMP)
	$(BIN)/python -m sph_lib.course.editions notebooks student --keep-changed
	$(BIN)/jupyter lab --notebook-dir=student --port=$(PORT) $(ROOT_FLAG)

instructor-lab: $(STAMP)
	$(BIN)/jupyter lab --notebook-dir=notebooks --port=$(PORT) $(ROOT_FLAG)

test: $(STAMP)
	$(BIN)/python tests/two_sessions.py

test-fast: $(STAMP)
	$(BIN)/python tests/two_sessions.py --fast

run: $(STAMP)
	$(BIN)/python -m sph_lib --out results

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_density.py
	$(BIN)/python benchmarks/bench_widgets.py
	$(BIN)/python benchmarks/bench_interpolation.py
	$(BIN)/python benchmarks/bench_hydro.py
	$(BIN)/python benchmarks/bench_hub.py

hub-env:
	SPH_HUB_ENV=$(HUB_ENV) bash hub/build-env.sh

hub: hub-env
	SPH_HUB_ENV=$(HUB_ENV) SPH_HUB_PORT=$(HUB_PORT) SPH_HUB_EXCHANGE=$(HUB_EXCHANGE) \
		$(HUB_ENV)/bin/python hub/start.py

notebooks: $(STAMP)
	$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
		--ExecutePreprocessor.kernel_name=python3 --ExecutePreprocessor.timeout=120 $(LESSONS)

student: $(STAMP)
	$(BIN)/python -m sph_lib.course.editions notebooks student $(if $(FORCE),--force)

stamp: $(STAMP)
	$(BIN)/python -m sph_lib.course.editions --stamp notebooks

report: $(STAMP)
	$(BIN)/python -m sph_lib.course.reports $(NOTEBOOKS) --out $(REPORTS) $(if $(ALLOW_ERRORS),--allow-errors)

app: $(STAMP)
	@echo "density explorer: http://localhost:$(APP_PORT)/ (Ctrl-C to stop)"
	JUPYTER_PATH=app/jupyter $(BIN)/voila app/density_app.ipynb --template=sph_app \
		--no-browser --port=$(APP_PORT) --Voila.ip=127.0.0.1

release: $(STAMP)
	$(BIN)/python -m sph_lib.course.release notebooks --out $(RELEASE)

handin: $(STAMP)
	$(BIN)/python -m sph_lib.course.handin --notebooks student $(if $(ID),--id='$(ID)')

# student/ and handin/ hold a student's own work, release/ the releases' history: no target
# removes them
clean:
	rm -rf $(VENV) results reports notebooks/results benchmarks/output .pytest_cache .hypothesis
