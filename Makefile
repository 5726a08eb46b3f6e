# Quick start: `make demo` (set up .venv and run the offline simulation),
# `make test` (set up if needed, then the whole test suite: the ROS-less suite,
# `make test-fast`, then the real-ROS stage, `make test-ros`).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
PKGS   := cdpr_kinematics cdpr_common cdpr_hardware_interface cdpr_planning cdpr_control \
          cdpr_hw_can cdpr_recording cdpr_simulation cdpr_bringup
STAMP  := $(VENV)/.installed
SETUP_PY := $(foreach p,$(PKGS),ros_ws/src/$(p)/setup.py)

.PHONY: setup demo test test-fast test-ros test-compat bench bench-ros fuzz clean clean-ros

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

# Both stages run (a failure of the first does not hide the second); either fails it.
# Every test runs once: the packages' own tests (ros_ws/src/<pkg>/test, their ament
# linters included) in the real-ROS stage's `colcon test`, under ROS's Python, so the
# ROS-less stage runs tests/ only; it runs the package tests too when the real-ROS stage is
# skipped (CDPR_SKIP_ROS=1). `make test-fast` alone runs everything without ROS.
test: setup
	@fast=0; $(MAKE) --no-print-directory test-fast \
	    FAST_ARGS="$(if $(filter 1,$(CDPR_SKIP_ROS)),,tests)" || fast=$$?; \
	ros=0; $(MAKE) --no-print-directory test-ros || ros=$$?; \
	echo "make test: ROS-less suite exit $$fast, real-ROS stage exit $$ros"; \
	test $$fast = 0 && test $$ros = 0

# The ROS-less suite (.venv, no ROS 2): everything but the system tests tests/ros/.
FAST_ARGS ?=
test-fast: setup
	$(BIN)/python -m pytest --ignore=tests/ros $(FAST_ARGS)

# The real-ROS stage (scripts/ros_stage.sh): ROS 2 Jazzy from ../shared/ros2, .venv-ros,
# colcon build + colcon test of ros_ws, then the system tests tests/ros/ against
# `ros2 launch` of the stack. Fails without ../shared/ros2; CDPR_SKIP_ROS=1 skips it
# (loudly). ROS_PYTEST_ARGS go to the system tests' pytest (e.g. -k lifecycle -x).
ROS_PYTEST_ARGS ?=
test-ros:
	bash scripts/ros_stage.sh $(ROS_PYTEST_ARGS)

# Same suite on Python 3.12 with numpy 1.26 (the other end of the supported
# range); skipped with a message where no python3.12 is installed.
PYENV_ROOT ?= $(shell pyenv root 2>/dev/null)
COMPAT_PYTHON ?= $(firstword $(wildcard $(PYENV_ROOT)/versions/3.12*/bin/python3.12) python3.12)
COMPAT_VENV   := .venv-compat

test-compat:
	@if ! $(COMPAT_PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null; then \
	    echo "test-compat: $(COMPAT_PYTHON) not available; compatibility run skipped"; exit 0; fi; \
	set -e; \
	test -x $(COMPAT_VENV)/bin/python || $(COMPAT_PYTHON) -m venv $(COMPAT_VENV); \
	$(COMPAT_VENV)/bin/python -m pip install --quiet --upgrade pip; \
	$(COMPAT_VENV)/bin/python -m pip install --quiet -c constraints-compat.txt \
	    -r requirements.txt -r requirements-test.txt; \
	$(COMPAT_VENV)/bin/python -m pip install --quiet --no-deps $(foreach p,$(PKGS),-e ros_ws/src/$(p)); \
	bash scripts/install_system_deps.sh; \
	$(COMPAT_VENV)/bin/python -c 'import sys, numpy, scipy; print("test-compat: Python", sys.version.split()[0], "numpy", numpy.__version__, "scipy", scipy.__version__)'; \
	echo "test-compat: linters deselected here (the PyPI ament_flake8 pins flake8 4.0.1, which does not run on 3.12); they run in 'make test'"; \
	echo "test-compat: the system tests tests/ros/ need ROS 2 (Python 3.11 only); they run in 'make test-ros'"; \
	$(COMPAT_VENV)/bin/python -m pytest -p no:cacheprovider -m 'not linter' --ignore=tests/ros

# Every benchmark without ROS, then the whole stack through real ROS 2 (bench-ros).
bench: setup
	$(BIN)/python benchmarks/run_all.py
	$(MAKE) --no-print-directory bench-ros

# benchmarks/bench_ros.py in the real-ROS stage's environment (builds ros_ws first).
BENCH_ROS_ARGS ?=
bench-ros:
	bash scripts/ros_stage.sh --bench $(BENCH_ROS_ARGS)

# The property-based tests of every input boundary (tests/properties) with the
# hypothesis profile 'fuzz': FUZZ_EXAMPLES examples per property instead of the 60
# of `make test`; prints the statistics of each property.
FUZZ_EXAMPLES ?= 3000
fuzz: setup
	HYPOTHESIS_PROFILE=fuzz FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q \
	    -p no:cacheprovider tests/properties --hypothesis-show-statistics --durations=15

clean:
	rm -rf $(VENV) $(COMPAT_VENV) runs build install log .pytest_cache

# The colcon workspace's build/install/log and the ROS venv of `make test-ros`.
clean-ros:
	rm -rf ros_ws/build ros_ws/install ros_ws/log .venv-ros
