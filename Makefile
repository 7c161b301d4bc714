# demcal: set-up, checks and benchmarks. `make setup` then `make test`.
VENV   := .venv
PY     := $(VENV)/bin/python
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
PYTHON ?= python3

.PHONY: setup liggghts render-libs browser slurm venv test test-fast test-cluster lint docs examples bench bench-executors bench-stability bench-shapes validate validate-page clean

setup: liggghts render-libs browser slurm venv

# Install Debian package(s) $(2) unless the command $(1) is already on PATH.
define apt_unless_found
	@if command -v $(1) >/dev/null 2>&1; then \
		echo "$(1) found at $$(command -v $(1))"; \
	else \
		$(SUDO) apt-get update && \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(2); \
	fi
endef

# LIGGGHTS 3.8.0 from Debian (the `liggghts` binary; it pulls in Open MPI's mpirun).
liggghts:
	$(call apt_unless_found,liggghts,liggghts)

# Mesa's EGL and software OpenGL, for pictures without a display (pyvista/VTK).
RENDER_PKGS := libegl1 libegl-mesa0 libgl1-mesa-dri
render-libs:
	@if dpkg -s $(RENDER_PKGS) >/dev/null 2>&1; then \
		echo "EGL and Mesa found"; \
	else \
		$(SUDO) apt-get update && \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(RENDER_PKGS); \
	fi

# Debian's Chromium, headless, for the test that looks at the HTML reports as a reader would.
browser:
	$(call apt_unless_found,chromium,chromium)

# Debian's slurm-wlm and munge, for the single-node SLURM of `make test-cluster`.
slurm:
	$(call apt_unless_found,slurmctld,slurm-wlm munge)

venv:
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'

# Tests run in parallel (pytest-xdist), one worker per core; `make test-fast` leaves out
# every test that runs LIGGGHTS (marker `liggghts`) and takes well under a minute.
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
test: lint docs
	$(PY) -m pytest -q -n $(JOBS) --dist loadgroup --durations=10 -m "not cluster"

# A single-node SLURM on this machine (tests/cluster/slurm.sh), a tiny calibration whose
# Dask workers are its batch jobs (dask-jobqueue), the local answer beside it; then stopped.
SLURM_ROOT ?= /tmp/demcal-slurm
test-cluster:
	SLURM_ROOT=$(SLURM_ROOT) tests/cluster/slurm.sh
	SLURM_CONF=$(SLURM_ROOT)/slurm.conf $(PY) -m pytest -q -m cluster tests/cluster; \
		status=$$?; SLURM_ROOT=$(SLURM_ROOT) tests/cluster/slurm.sh stop; exit $$status

test-fast: lint
	$(PY) -m pytest -q -n $(JOBS) --dist loadgroup -m "not liggghts"

# ruff, the import-linter contracts of pyproject.toml (the stages import downward only)
# and mypy over demcal/ (its configuration in pyproject.toml), at zero errors
lint:
	$(VENV)/bin/ruff check demcal tests benchmarks
	$(VENV)/bin/ruff format --check demcal tests benchmarks
	$(VENV)/bin/lint-imports
	$(VENV)/bin/mypy

# the documentation site (mkdocs-material) into build/site; --strict: a broken link fails
docs:
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet

# a plain hand-written deck of the reference scene beside demcal's careful and default
# runs, each on 2 MPI ranks from an empty cache (about 10 min on 2 cores)
bench:
	$(PY) benchmarks/bench_run.py --ranks 2

# docs/validation.md from full-size runs of the thesis's and Zhou's cases, and the thesis
# material calibrated to 28.9° (chord): what the committed run records hold is read,
# the rest runs through runs/ (hours on 2 cores) and is recorded as it lands
validate:
	$(VENV)/bin/demcal study validate --jobs 2 --docs docs --readme README.md \
		--zhou tests/data/reference/zhou2002_dem_parameters.csv

# docs/validation.md from the committed run records alone (docs/records/validation/):
# no LIGGGHTS run starts; the page names the rows that wait for runs
VALIDATE_EMPTY_CACHE := build/validate-records-only
validate-page:
	rm -rf $(VALIDATE_EMPTY_CACHE)
	$(VENV)/bin/demcal study validate --budget-min 0 --docs docs --runs $(VALIDATE_EMPTY_CACHE) \
		--readme README.md --zhou tests/data/reference/zhou2002_dem_parameters.csv

# docs/examples/: a smoke calibration's summary, material card and HTML report, and the
# reference heap picture of the README, made by the current code (tests/test_examples.py
# fails when the examples no longer match it); about 3 min on 2 cores
EXAMPLES := build/examples
examples:
	rm -rf $(EXAMPLES)
	$(VENV)/bin/demcal calibrate smoke --target 16 --out $(EXAMPLES)/cal --runs $(EXAMPLES)/runs || test -f $(EXAMPLES)/cal/calibration.json
	mkdir -p docs/examples
	cp $(EXAMPLES)/cal/calibration.json $(EXAMPLES)/cal/material.json $(EXAMPLES)/cal/material.liggghts docs/examples/
	@# the card names its runs' folders as absolute paths: shipped, they are the repository's
	$(PY) -c "import os, pathlib; p = pathlib.Path('docs/examples/material.json'); \
		p.write_text(p.read_text().replace(os.getcwd() + '/', ''))"
	$(VENV)/bin/demcal report $(EXAMPLES)/cal --out docs/examples/calibration_report.html
	$(VENV)/bin/demcal run thesis_spheres --np 2 --out $(EXAMPLES)/runs --json > $(EXAMPLES)/reference.json
	$(PY) -c "import json, shutil; r = json.load(open('$(EXAMPLES)/reference.json')); \
		shutil.copy(r['run_dir'] + '/heap.png', 'docs/heap_thesis_spheres.png')"

bench-executors:
	$(PY) benchmarks/bench_executors.py

bench-stability:
	$(PY) benchmarks/bench_stability.py

bench-shapes:
	$(PY) benchmarks/bench_shapes.py

clean:
	rm -rf runs .pytest_cache .ruff_cache .mypy_cache
