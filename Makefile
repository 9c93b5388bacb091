# Two entry points, each installing what it needs into ./.venv on first use:
#   make case-study   reproduce the paper's experiment (section 4) in simulation
#   make test         run the test suite
PYTHON ?= python3
VENV   ?= .venv
# extra pip arguments, e.g. PIP_ARGS='pin==4.1.0' (the lowest supported, see .ci/run)
PIP_ARGS ?=
BIN     = $(VENV)/bin

.PHONY: case-study test lint bench install

$(BIN)/.installed: pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[all]' $(PIP_ARGS)
	# the optional compiled regressor kernel (about a minute; without a C++ compiler the
	# pure-Python path runs and this says why)
	$(BIN)/python -m regressor_ctrl.accel build --if-possible --quiet
	touch $@

install: $(BIN)/.installed

case-study: $(BIN)/.installed
	$(BIN)/regressor-ctrl case-study --out results

test: $(BIN)/.installed
	$(BIN)/python -m pytest -n 2 --dist loadfile

lint: $(BIN)/.installed
	$(BIN)/ruff check . && $(BIN)/ruff format --check . && $(BIN)/mypy

bench: $(BIN)/.installed
	for f in benchmarks/*.py; do $(BIN)/python $$f || exit 1; done
