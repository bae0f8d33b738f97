# Quick start: `make demo` and `make test` (see README.md).
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: demo test test-fast validate lint install clean api-docs

$(STAMP): pyproject.toml scripts/ensure-venv.sh
	bash scripts/ensure-venv.sh $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/wheelloader demo --out $(OUT)

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -m "not validation"

# the long validation runs: the shoveling simulation (blade draft, statics, LIGGGHTS, scale
# studies) and the calibrations' twin experiments on the DEM (static and mechanical)
validate: $(STAMP)
	$(PY) -m pytest -m validation

test-fast: $(STAMP)
	$(PY) -m pytest -m "not slow and not validation"

api-docs: $(STAMP)
	PYTHONPATH=src $(PY) scripts/api_reference.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(OUT) .pytest_cache build dist src/*.egg-info
