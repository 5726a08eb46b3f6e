# Quick start: `make demo` (set up .venv and run the offline simulation),
# `make test` (set up if needed, then the whole test suite).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
PKGS   := cdpr_kinematics cdpr_control cdpr_hw_can cdpr_bringup
STAMP  := $(VENV)/.installed
SETUP_PY := $(foreach p,$(PKGS),ros_ws/src/$(p)/setup.py)

.PHONY: setup demo test bench lint clean

setup: $(STAMP)

$(STAMP): requirements.txt requirements-test.txt $(SETUP_PY) scripts/install_system_deps.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt -r requirements-test.txt
	$(BIN)/python -m pip install --quiet --no-deps $(foreach p,$(PKGS),-e ros_ws/src/$(p))
	bash scripts/install_system_deps.sh
	touch $(STAMP)

demo: setup
	$(BIN)/cdpr sim circle --out runs/demo

test: setup
	$(BIN)/python -m pytest

bench: setup
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) runs build install log .pytest_cache
