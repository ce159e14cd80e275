# Two commands on a fresh machine: `make run` (install + quick main job) and `make test`
# (install + the whole test suite). Both go through `make install`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install run run-full test bench clean

install: $(STAMP)

$(STAMP): pyproject.toml scripts/system-deps.sh
	bash scripts/system-deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	$(BIN)/python -c "import open3d, pybullet, clingo, rdflib, cv2, sklearn" 
	touch $(STAMP)

# Until the twin's main job lands, the main job builds the KB from the real RoCS dataset.
REAL_RUN := runs/rocs-dataset
run: install
	$(BIN)/rocs import-rocs data/rocs-dataset $(REAL_RUN)
	$(BIN)/rocs build-kb $(REAL_RUN)
	$(BIN)/rocs export tuples $(REAL_RUN) -o $(REAL_RUN)/exports/tuples.csv
	$(BIN)/rocs export rocs-json $(REAL_RUN) -o $(REAL_RUN)/exports/rocs-json
	$(BIN)/rocs export asp $(REAL_RUN) -o $(REAL_RUN)/exports/kb.lp
	@echo "knowledge base and exports in $(REAL_RUN)"

test: install
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) runs .pytest_cache
