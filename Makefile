# Quick start: `make demo`, then `make app`; `make test` (the whole suite, longest) last. The rest is for developers.
PYTHON ?= $(shell command -v python3.11 || command -v python3 || command -v python)
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out
# numba's on-disk cache of compiled kernels: one folder in the checkout, shared by the test workers, the
# CLI subprocesses and the demo (a fresh clone compiles once, then loads in about a second)
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba-cache

.PHONY: venv demo test coverage lint perf readme clean app

venv: $(STAMP)

# Reinstalls only when pyproject.toml changes; the package is editable, so code edits need nothing.
# pip shows its own progress (one line per package, a bar per download); the first install takes minutes.
$(STAMP): pyproject.toml
	@echo "[install 1/3] creating $(VENV) with $(PYTHON)"
	$(PYTHON) -m venv $(VENV)
	@echo "[install 2/3] upgrading pip"
	$(PY) -m pip install --quiet --upgrade pip
	@echo "[install 3/3] installing hea-toolkit and its dependencies (pip lists each package)"
	$(PY) -m pip install --progress-bar on -e '.[test,fem]'
	@touch $(STAMP)
	@echo "[install] done: $(VENV)"

demo: $(STAMP)
	$(VENV)/bin/hea pipeline --out $(OUT)

# The interactive app on http://127.0.0.1:8050/ (store hea.db: created and filled on first start, the bundled
# files it lacks added on later starts); Ctrl-C stops it.
app: $(STAMP)
	$(VENV)/bin/hea app --out $(OUT)

# --no-loadscope-reorder: files go to the workers in collection order, longest first (tests/conftest.py)
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder

# Line coverage (pytest-cov, CLI subprocesses included): one figure per package, the page in $(OUT)/coverage/.
COVERED := hea_core elastomers actuator_design bench control vision rig hea
coverage: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder --cov --cov-report=html:$(OUT)/coverage
	@for p in $(COVERED); do \
	    printf '%-16s %6s %%\n' $$p "$$($(PY) -m coverage report --include="$(CURDIR)/$$p/*" --format=total)"; done
	@printf '%-16s %6s %%\n' all "$$($(PY) -m coverage report --format=total)"

# ruff: lint and format check (configured in pyproject.toml); `ruff format .` fixes the format.
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

perf: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,perf]' || true
	$(PY) perf/run_all.py

# Refresh the README's generated figures and numbers from the last `make demo`.
readme: $(STAMP)
	$(PY) scripts/update_readme.py $(OUT)

clean:
	rm -rf $(OUT) hea.db build *.egg-info .numba-cache
