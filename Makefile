# regrasp: `make demo` runs a full simulated regrasp, `make test` runs the tests.
# Both build .venv when it is missing or stale; `make setup` does only that. `make lint` runs ruff
# (lint and format check) over src, test and benchmarks and mypy over the ROS-free core.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3.11
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build
IFACE_SRC := $(shell find src/regrasp_interfaces -type f -not -name '*~' | sort)
TF2_SRC := $(shell find vendor/tf2_msgs -type f -not -name '*~' | sort)
COMMA := ,
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export AMENT_PREFIX_PATH := $(CURDIR)/$(VENV)
DEMO_OUT ?= out/demo
PYTEST_ARGS ?=
# Test processes (pytest-xdist): a module stays on one worker (its graph fixtures are per module),
# each worker on ROS domains of its own (test/conftest.py). PYTEST_WORKERS=0: one process.
PYTEST_WORKERS ?= 2
XDIST = $(if $(filter 0,$(PYTEST_WORKERS)),,-n $(PYTEST_WORKERS) --dist loadfile)

.PHONY: setup lint test test-fast test-open demo bench clean distclean configs
.DELETE_ON_ERROR:

setup: $(VENV)/.stamp-project

# Step 1: the interpreter. A venv of another Python than 3.11 is stale.
$(VENV)/.stamp-python:
	@command -v $(PYTHON) >/dev/null || { echo "make setup: step 'python' failed: $(PYTHON) not found (Python 3.11 is required)" >&2; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' || { echo "make setup: step 'python' failed: $(PYTHON) is not Python 3.11" >&2; exit 1; }
	@if [ -x $(VPY) ] && ! $(VPY) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then echo "make setup: .venv is stale, rebuilding"; rm -rf $(VENV); fi
	@[ -x $(VPY) ] || { echo "make setup: creating $(VENV)"; $(PYTHON) -m venv $(VENV) || { echo "make setup: step 'venv' failed" >&2; exit 1; }; }
	@touch $@

# Step 2: pinned dependencies (requirements.lock; requirements.in says which are direct).
$(VENV)/.stamp-deps: requirements.lock $(VENV)/.stamp-python
	@echo "make setup: installing pinned dependencies"
	@$(VPY) -m pip install -q --disable-pip-version-check -r requirements.lock || { echo "make setup: step 'dependencies' failed (pip install -r requirements.lock)" >&2; exit 1; }
	@touch $@

# Step 3: the rosidl packages, built with ament_cmake from the wheels and installed into the venv
# prefix, each rebuilt only when its files change: vendor/tf2_msgs (no wheel has it; /tf needs it)
# first, then src/regrasp_interfaces.
# $(call build_iface,NAME,SRC_DIR,IMPORT_CHECK)
define build_iface
	@echo "make setup: building $(1)"
	@PYINC=$$($(VPY) -c 'import sysconfig; print(sysconfig.get_paths()["include"])'); \
	NPINC=$$($(VPY) -c 'import numpy; print(numpy.get_include())'); \
	export CMAKE_PREFIX_PATH=$(CURDIR)/$(VENV) PATH=$(CURDIR)/$(VENV)/bin:$$PATH; \
	mkdir -p $(BUILD); touch $(BUILD)/COLCON_IGNORE; \
	{ cmake -S $(2) -B $(BUILD)/$(1) -DCMAKE_INSTALL_PREFIX=$(CURDIR)/$(VENV) \
	    -DPython3_EXECUTABLE=$(CURDIR)/$(VPY) -DREGRASP_PYTHON_INCLUDE_DIRS="$$PYINC;$$NPINC" -DBUILD_TESTING=OFF \
	    > $(BUILD)/$(1)-configure.log 2>&1 || { tail -n 40 $(BUILD)/$(1)-configure.log; echo "make setup: step '$(1) configure' failed, see $(BUILD)/$(1)-configure.log" >&2; exit 1; }; }; \
	{ cmake --build $(BUILD)/$(1) -j2 > $(BUILD)/$(1)-build.log 2>&1 || { tail -n 40 $(BUILD)/$(1)-build.log; echo "make setup: step '$(1) build' failed, see $(BUILD)/$(1)-build.log" >&2; exit 1; }; }; \
	{ cmake --install $(BUILD)/$(1) > $(BUILD)/$(1)-install.log 2>&1 || { echo "make setup: step '$(1) install' failed, see $(BUILD)/$(1)-install.log" >&2; exit 1; }; }
	@$(VPY) -c '$(3)' || { echo "make setup: step '$(1) import' failed" >&2; exit 1; }
endef

$(VENV)/.stamp-tf2-msgs: $(TF2_SRC) $(VENV)/.stamp-deps
	$(call build_iface,tf2_msgs,vendor/tf2_msgs,import tf2_msgs.msg$(COMMA) tf2_msgs.srv$(COMMA) tf2_msgs.action)
	@touch $@

$(VENV)/.stamp-interfaces: $(IFACE_SRC) $(VENV)/.stamp-tf2-msgs
	$(call build_iface,regrasp_interfaces,src/regrasp_interfaces,import regrasp_interfaces.msg$(COMMA) regrasp_interfaces.action$(COMMA) regrasp_interfaces.srv)
	@touch $@

# Step 4: the suite itself, editable, with its console scripts (.venv/bin/regrasp).
$(VENV)/.stamp-project: pyproject.toml $(VENV)/.stamp-interfaces
	@echo "make setup: installing the regrasp packages"
	@$(VPY) -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e . || { echo "make setup: step 'project install' failed" >&2; exit 1; }
	@touch $@

LINT_PATHS := src test benchmarks

lint: setup
	$(VENV)/bin/ruff check $(LINT_PATHS)
	$(VENV)/bin/ruff format --check $(LINT_PATHS)
	$(VENV)/bin/mypy

# The real-time runs (marker wall_clock) after the parallel part, alone: beside another test on
# this 2-core host their graph would miss its deadlines for the neighbour's sake.
test: setup
	$(VPY) -m pytest -m "not open_issue and not wall_clock" $(XDIST) $(PYTEST_ARGS)
	$(VPY) -m pytest -m "wall_clock and not open_issue" $(PYTEST_ARGS) || [ $$? -eq 5 ]
	$(MAKE) --no-print-directory colcon-check

# The xfail runs of open issues' known gaps (they say what still falls short; see the reasons).
test-open: setup
	$(VPY) -m pytest -m open_issue $(PYTEST_ARGS)

# The ROS packages build and install with colcon (PyPI, pinned in requirements-colcon.lock) in a
# temporary workspace against the venv's ROS, and every installed executable starts and stops.
colcon-check: setup
	@$(VPY) -m pip install -q --disable-pip-version-check -r requirements-colcon.lock
	tools/colcon_check.sh $(VENV)

# Python 3.12 (apt ROS 2 Jazzy's Python): a venv without pybullet (no cp312 wheel here) runs every
# test that does not need the simulator (marker `sim`, set by test/conftest.py). The interpreter:
# $(PYTHON312), else `python3.12` on PATH, else pyenv's; without one the target says so and
# exits 0 (skipped, with the reason).
PYTHON312 ?= $(shell for p in $$(command -v python3.12) $$(ls -d $$(pyenv root 2>/dev/null || echo $$HOME/.pyenv)/versions/3.12*/bin/python3.12 2>/dev/null); do $$p -c 'import sys; sys.exit(sys.version_info[:2] != (3, 12))' 2>/dev/null && echo $$p && break; done)
VENV312 := .venv312
test-py312:
	@if [ -z "$(PYTHON312)" ]; then \
	  echo "make test-py312: SKIPPED: no Python 3.12 interpreter (set PYTHON312=/path/to/python3.12; Debian 12 has none, pyenv or uv can provide one)"; \
	else $(MAKE) --no-print-directory test-py312-run PYTHON312=$(PYTHON312); fi

test-py312-run:
	@[ -x $(VENV312)/bin/python ] || $(PYTHON312) -m venv $(VENV312)
	@mkdir -p $(BUILD) && grep -v -i '^pybullet' requirements.lock > $(BUILD)/requirements-py312.txt
	$(VENV312)/bin/python -m pip install -q --disable-pip-version-check -r $(BUILD)/requirements-py312.txt
	@touch $(VENV312)/.stamp-python $(VENV312)/.stamp-deps
	$(MAKE) --no-print-directory VENV=$(VENV312) BUILD=$(BUILD)/py312 PYTHON=$(PYTHON312) $(VENV312)/.stamp-interfaces
	$(VENV312)/bin/python -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
	$(VENV312)/bin/python -m pytest -m "not sim and not slow and not open_issue" $(XDIST) $(PYTEST_ARGS)

# Everything but the slow end-to-end runs.
test-fast: setup
	$(VPY) -m pytest -m "not slow and not open_issue" $(XDIST) $(PYTEST_ARGS)

# config/ros/: the overlays (config/*.yaml with `base:`) flattened for tools that read ROS 2
# params files themselves; the regrasp commands and nodes merge overlays on their own.
configs: setup
	$(VPY) tools/flatten_configs.py

demo: setup
	$(VENV)/bin/regrasp demo --out $(DEMO_OUT)

# Rerun every campaign and demo case behind a figure in README.md and docs/, write results/ and
# rewrite the marked tables (RESULTS_ARGS=--light skips the simulator's; --only NAME,...).
RESULTS_ARGS ?=
results: setup
	$(VENV)/bin/regrasp results $(RESULTS_ARGS)

bench: setup
	for b in benchmarks/*.py; do $(VPY) $$b; done

clean:
	rm -rf $(BUILD) out .pytest_cache

distclean: clean
	rm -rf $(VENV)
