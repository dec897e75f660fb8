# Two commands on a fresh machine: `make demo` and `make test`.
# Each creates .venv and installs the package (with its test extra) when needed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)  ## the main job on the built-in cross example
	$(BIN)/caging-verify conditions cross
	$(BIN)/caging-verify check cross --d 65

test: $(STAMP)  ## the whole test suite
	$(BIN)/python -m pytest

lint: $(STAMP)  ## ruff and mypy (configured in pyproject.toml)
	$(BIN)/ruff check . && $(BIN)/mypy

bench: $(STAMP)  ## the benchmarks (not part of the tests)
	$(BIN)/python benchmarks/run.py

clean:
	rm -rf $(VENV) build *.egg-info
