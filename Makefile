# Two commands on a fresh machine: `make demo` and `make test`.
# Each creates .venv and installs what it needs by itself: `demo` the package alone,
# `test` the package with its test extra (pytest, the notebook runner, ezdxf).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin

.PHONY: demo test test-fast lint figures docs bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed-demo: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e .
	@echo "compiling the numba kernels once, as part of the install (about 25 s on 2 cores; cached for every later run)"
	$(BIN)/caging-verify check cross --d 65 --resolution 4 --angle-resolution 8 --quiet > /dev/null
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $@ $(VENV)/.installed-demo

demo: $(VENV)/.installed-demo  ## the main job on the built-in cross example
	$(BIN)/caging-verify conditions cross
	$(BIN)/caging-verify check cross --d 65

test: $(VENV)/.installed-test  ## the whole test suite on every core, with line coverage of cspace, conditions, verify
	$(BIN)/python -m pytest -n auto --cov --cov-report=term

test-fast: $(VENV)/.installed-test  ## the edit-run loop: every test not marked slow, on every core, no coverage
	$(BIN)/python -m pytest -n auto -m "not slow" -q

lint: $(VENV)/.installed-test  ## ruff check, ruff format --check and mypy (configured in pyproject.toml)
	$(BIN)/ruff check . && $(BIN)/ruff format --check . && $(BIN)/mypy

figures: $(VENV)/.installed-demo  ## redraw docs/figures/
	$(BIN)/python docs/figures.py

docs: $(VENV)/.installed-test  ## rewrite every example output in README.md and docs/, render the notebooks
	$(BIN)/python docs/generate.py --notebooks

bench: $(VENV)/.installed-test  ## the benchmarks (not part of the tests)
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf $(VENV) build *.egg-info
