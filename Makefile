# Quick start: `make demo` and `make test` (see README.md).
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: demo test test-fast validate lint install clean api-docs browser

$(STAMP): pyproject.toml scripts/ensure-venv.sh
	bash scripts/ensure-venv.sh $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

# the project runner on the bundled demo project (examples/projects/demo.yaml): report in $(OUT)/report.html
demo: $(STAMP)
	$(VENV)/bin/wheelloader run examples/projects/demo.yaml --out $(OUT)

# headless Chromium for the report's browser test (tests/project/test_browser.py): installed
# when missing and we are root, otherwise that test skips and says why
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get install -y -q chromium >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && \
	      apt-get install -y -q chromium >/dev/null 2>&1; } || echo "chromium could not be installed: the browser test skips"; \
	  else echo "chromium missing (not root or no apt-get): the browser test skips"; fi; }

test: $(STAMP) browser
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
