# SPH density estimation in 1D: the student's commands.
#   make lab     - JupyterLab on this folder (the first time: builds .venv, a few minutes)
#   make update  - bring in the lecturer's latest release; every change you made is kept
#   make handin  - handin/<your-id>.zip: your notebooks and their HTML reports
#                  (asks for your student ID; or: make handin ID=your-id)
# .venv is (re)built whenever environment.txt or pyproject.toml is newer than it. On a
# JupyterHub the course's Python is already installed and used as it is; COURSE_PYTHON=...
# names another Python that has the course's packages.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PORT ?= 8888
ID ?=
ifdef JUPYTERHUB_USER
COURSE_PYTHON ?= python3
endif
PY := $(or $(COURSE_PYTHON),$(BIN)/python)
ENV := $(if $(COURSE_PYTHON),,$(STAMP))

.PHONY: lab update handin

$(STAMP): environment.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --disable-pip-version-check -q -r environment.txt
	@touch $@

# JupyterLab refuses to run as root (containers) unless told; harmless for other users
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)

lab: $(ENV)
	$(PY) -m jupyterlab --notebook-dir=. --port=$(PORT) $(ROOT_FLAG)

update: $(ENV)
	$(PY) -m nbgitpuller.pull "$$(git remote get-url origin)" "$$(git rev-parse --abbrev-ref HEAD)" .

handin: $(ENV)
	$(PY) -m sph_lib.course.handin --notebooks . $(if $(ID),--id='$(ID)')
