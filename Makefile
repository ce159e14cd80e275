# Two commands on a fresh machine: `make run` (install + quick main job) and `make test`
# (install + the whole test suite). Both go through `make install`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install run run-full test bench clean

install: $(STAMP)

# The import check stops the install when a library or a system library it links against is
# missing, rather than the tests later. Open3D comes with the test extra only (the tests read
# `rocs inspect`'s PLY files with it; RoCS never imports it) and needs system-deps.sh's GL
# libraries.
$(STAMP): pyproject.toml scripts/system-deps.sh
	bash scripts/system-deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	$(BIN)/python -c "import open3d, pybullet, clingo, rdflib, cv2, sklearn"
	touch $(STAMP)

# The main job on the twin, quick profile: every class, 2 instances, 2 repetitions.
run: install
	$(BIN)/rocs run --profile quick
	@echo "The full protocol (110 objects x 10 repetitions, resumable): $(BIN)/rocs run --profile full --workers 2"

run-full: install
	$(BIN)/rocs run --profile full --workers 2

# The layer rule (.importlinter) first: a backwards import fails the build.
test: install
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) runs .pytest_cache
