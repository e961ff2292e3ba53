# Two commands do all the set-up: `make demo` and `make test`.
# Each creates .venv in the repository root when missing, installs clearwater
# editable with what it needs, and compiles the demo's numba kernels once.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint venv bench clean train dist

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@# compile the demo's kernels once, at install, into numba's cache (later runs load them)
	$(BIN)/clearwater warmup --method rajesh2019 --method rajesh2019-clahe --method clearwater
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/clearwater demo -o demo-output

test: $(STAMP)
	$(BIN)/python -m pytest -q

# Lint, format check and type check; installs ruff and mypy (the lint extra) when missing.
LINT_STAMP := $(VENV)/.lint-installed
$(LINT_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[lint]'
	touch $(LINT_STAMP)

lint: $(LINT_STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

# Retrain the learned method's built-in weights (seeded; PyTorch comes with the test extra).
DATASETS ?= ../shared/datasets
train: $(STAMP)
	$(BIN)/clearwater train $(DATASETS)/uieb_train $(DATASETS)/lsui_train --seed 0 --epochs 30 --renders 1.6 \
		-o src/clearwater/nn/clearwater_net.npz --manifest src/clearwater/nn/clearwater_net.json

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

# A wheel of clearwater in dist/, built with the environment's setuptools (no download when it has one).
DIST ?= dist
dist: $(STAMP)
	rm -rf $(DIST)/clearwater-*.whl build
	$(BIN)/python -c 'import setuptools' 2>/dev/null || $(BIN)/python -m pip install --quiet 'setuptools>=77'
	$(BIN)/python -m pip wheel --quiet --no-deps --no-build-isolation --wheel-dir $(DIST) .

clean:
	rm -rf $(VENV) demo-output .pytest_cache dist build
