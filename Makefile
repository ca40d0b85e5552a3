# Two-command quick start: `make demo` and `make test`. Everything else is here for developers.
PYTHON ?= $(shell command -v python3.11 || command -v python3 || command -v python)
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out

.PHONY: venv demo test lint perf readme clean

venv: $(STAMP)

# Reinstalls only when pyproject.toml changes; the package is editable, so code edits need nothing.
# pip shows its own progress (one line per package, a bar per download); the first install takes minutes.
$(STAMP): pyproject.toml
	@echo "[install 1/3] creating $(VENV) with $(PYTHON)"
	$(PYTHON) -m venv $(VENV)
	@echo "[install 2/3] upgrading pip"
	$(PY) -m pip install --quiet --upgrade pip
	@echo "[install 3/3] installing hea-toolkit and its dependencies (pip lists each package)"
	$(PY) -m pip install --progress-bar on -e '.[test]'
	@touch $(STAMP)
	@echo "[install] done: $(VENV)"

demo: $(STAMP)
	$(VENV)/bin/hea pipeline --out $(OUT)

test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile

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
	rm -rf $(OUT) hea.db build *.egg-info
