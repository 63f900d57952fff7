# HUHR workspace: ROS 2 Jazzy from PyPI wheels in .venv, built with colcon.
#
#   make setup      venv + pinned packages + CMake path fix + colcon build (idempotent, stamped)
#   make test       setup, lint, typecheck, then pytest over tests/, src/*/test, huhr_*/test
#   make lint       ruff and codespell
#   make typecheck  mypy on huhr_core (strict; [tool.mypy] in pyproject.toml)
#   make demo       `huhr run --scenario paper`: the whole stack as processes, recorded
#   make lock       regenerate requirements/constraints.txt from the current venv
#   make clean      remove build/ install/ log/ (keeps .venv)
#   make distclean  clean + remove .venv
#
# Variables: PYTHON=/path/to/python3.x picks the venv interpreter (3.11-3.13);
# HUHR_SKIP_APT=1 skips the Debian package check; PYTEST_ARGS=... is passed to pytest.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:
MAKEFLAGS += --no-print-directory

ROOT := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
VENV := $(ROOT)/.venv
VPY := $(VENV)/bin/python
STAMPS := $(ROOT)/.stamps

REQ := requirements/requirements.txt
LOCK := requirements/constraints.txt

# Interpreter search order: python3 first when it is 3.11-3.13 (the lock file was
# generated with it), then the versioned names, then pyenv's installs by path
# (pyenv shims for versions that are not active just fail, and are skipped).
PYTHON_CANDIDATES := python3 python3.13 python3.12 python3.11 \
  $(sort $(wildcard $(HOME)/.pyenv/versions/3.13*/bin/python3)) \
  $(sort $(wildcard $(HOME)/.pyenv/versions/3.12*/bin/python3)) \
  $(sort $(wildcard $(HOME)/.pyenv/versions/3.11*/bin/python3))

# Debian packages needed at run time (MuJoCo offscreen rendering).
APT_PACKAGES := libosmesa6

# Everything colcon's build depends on: manifests, build files, interfaces.
PRUNE := \( -name '.?*' -o -path ./build -o -path ./install -o -path ./log -o -path ./bags \
  -o -name __pycache__ -o -name '*.egg-info' \) -prune
BUILD_INPUTS := $(shell find . $(PRUNE) -o -type f \( -name package.xml -o -name setup.py \
  -o -name setup.cfg -o -name CMakeLists.txt -o -name '*.msg' -o -name '*.srv' -o -name '*.action' \
  \) -print 2>/dev/null | LC_ALL=C sort)
PKG_DIRS := $(sort $(patsubst %/,%,$(dir $(filter %/package.xml,$(BUILD_INPUTS)))))

TEST_PATHS := $(wildcard tests) $(sort $(wildcard src/*/test)) $(sort $(wildcard huhr_*/test))
PYTEST_TIMEOUT ?= 600
PYTEST_ARGS ?=

COLCON_ARGS := --symlink-install --base-paths . \
  --cmake-args -DPython3_EXECUTABLE=$(VPY) -DPYTHON_EXECUTABLE=$(VPY)

# colcon's build and install trees must both exist, else the build stamp is stale.
COLCON_PRESENT := $(and $(wildcard install/setup.bash),$(wildcard build/COLCON_IGNORE))

.PHONY: help setup venv apt build test lint typecheck demo lock clean distclean FORCE

help:
	@sed -n '1,14p' $(firstword $(MAKEFILE_LIST)) | sed 's/^# \{0,1\}//'

setup: apt $(STAMPS)/colcon.stamp

venv: $(VENV)/.huhr-cmakefix.stamp

build: $(STAMPS)/colcon.stamp

# --- Debian packages: installed only when missing -------------------------------------------
apt:
	@if [ "$${HUHR_SKIP_APT:-0}" = 1 ]; then exit 0; fi; \
	missing=""; \
	for p in $(APT_PACKAGES); do \
	  dpkg -s "$$p" 2>/dev/null | grep -x 'Status: install ok installed' >/dev/null || missing="$$missing $$p"; \
	done; \
	if [ -z "$$missing" ]; then exit 0; fi; \
	echo "setup: installing Debian packages:$$missing"; \
	if [ "$$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then \
	  echo "setup: need root and apt-get to install$$missing (or set HUHR_SKIP_APT=1)" >&2; exit 1; \
	fi; \
	export DEBIAN_FRONTEND=noninteractive; \
	apt-get install -y -qq --no-install-recommends $$missing >/dev/null 2>&1 || { \
	  apt-get update -qq && apt-get install -y -qq --no-install-recommends $$missing; }

# --- virtual environment -------------------------------------------------------------------
$(VENV)/pyvenv.cfg:
	@py="$${PYTHON:-}"; \
	if [ -z "$$py" ]; then \
	  for c in $(PYTHON_CANDIDATES); do \
	    p=$$(command -v "$$c" 2>/dev/null) || continue; \
	    if "$$p" -c 'import sys; sys.exit(not (3, 11) <= sys.version_info[:2] <= (3, 13))' 2>/dev/null; \
	    then py=$$("$$p" -c "import sys; print(sys.executable)"); break; fi; \
	  done; \
	fi; \
	if [ -z "$$py" ]; then echo "setup: no Python 3.11-3.13 found (tried: $(PYTHON_CANDIDATES))" >&2; exit 1; fi; \
	echo "setup: creating .venv with $$py ($$("$$py" -c 'import platform; print(platform.python_version())'))"; \
	rm -rf "$(VENV)"; \
	"$$py" -m venv "$(VENV)"; \
	touch "$(VENV)/COLCON_IGNORE"

$(VENV)/.huhr-pip.stamp: $(VENV)/pyvenv.cfg $(REQ) $(LOCK)
	@echo "setup: installing pinned requirements into .venv"
	@$(VPY) -m pip install --quiet --disable-pip-version-check -r $(REQ) -c $(LOCK)
	@touch $@

$(VENV)/.huhr-cmakefix.stamp: $(VENV)/.huhr-pip.stamp tools/fix_cmake_paths.py
	@$(VPY) tools/fix_cmake_paths.py --prefix $(VENV)
	@touch $@

# --- colcon build --------------------------------------------------------------------------
# A renamed or removed data file leaves a dangling link in build/ and install/ under
# --symlink-install, and colcon then fails to copy it: such links are deleted first.
# The list of build inputs and of non-Python files in the packages (data_files such as
# config, launch or model files are installed as symlinks; a new one needs a rebuild).
# It is rewritten only when its content changes, so its mtime tracks additions/removals.
$(STAMPS)/colcon-inputs.list: FORCE
	@mkdir -p $(STAMPS)
	@{ printf '%s\n' $(BUILD_INPUTS); \
	  $(if $(PKG_DIRS),find $(PKG_DIRS) $(PRUNE) -o -type f ! -name '*.py' ! -name '*.pyc' -print;) \
	  echo "python=$(VPY)"; } | LC_ALL=C sort -u > $@.tmp
	@if cmp -s $@.tmp $@; then rm -f $@.tmp; else mv -f $@.tmp $@; fi

$(STAMPS)/colcon.stamp: $(VENV)/.huhr-cmakefix.stamp colcon.meta tools/link_workspace.py $(BUILD_INPUTS) \
    $(STAMPS)/colcon-inputs.list $(if $(COLCON_PRESENT),,FORCE)
	@echo "setup: colcon build ($(words $(PKG_DIRS)) packages: $(notdir $(PKG_DIRS)))"
	@for d in .venv bags; do if [ -d "$$d" ] && [ ! -e "$$d/COLCON_IGNORE" ]; then touch "$$d/COLCON_IGNORE"; fi; done
	@export PATH="$(VENV)/bin:$$PATH" AMENT_PREFIX_PATH="$(VENV)" CMAKE_PREFIX_PATH="$(VENV)" \
	  VIRTUAL_ENV="$(VENV)"; \
	unset COLCON_PREFIX_PATH PYTHONPATH; \
	cd $(ROOT) && { [ ! -d build ] || find build install -xtype l -delete 2>/dev/null || true; } && \
	colcon build $(COLCON_ARGS)
	@$(VPY) tools/link_workspace.py
	@touch $@

# --- checks --------------------------------------------------------------------------------
# ruff, codespell and mypy take their settings from pyproject.toml (codespell and mypy read it
# from the working directory, hence the cd). pre-commit (.pre-commit-config.yaml) runs the same
# three, with import sorting added to ruff's rules.
lint: $(VENV)/.huhr-pip.stamp
	@$(VENV)/bin/ruff check $(ROOT)
	@cd $(ROOT) && $(VENV)/bin/codespell

typecheck: $(VENV)/.huhr-pip.stamp
	@cd $(ROOT) && $(VENV)/bin/mypy --config-file pyproject.toml

test: setup
	@$(MAKE) lint
	@$(MAKE) typecheck
	@cd $(ROOT) && HUHR_FRESH_DOMAIN=1 bash tools/in_env.sh \
	  python -m pytest -o timeout=$(PYTEST_TIMEOUT) $(TEST_PATHS) $(PYTEST_ARGS)

demo: setup
	@cd $(ROOT) && rm -rf bags/runs/paper && HUHR_FRESH_DOMAIN=1 bash tools/in_env.sh huhr run --scenario paper --out bags/runs/paper
	@echo "demo: results in bags/runs/paper (kpis.json, figures, logs/, bag/); 'huhr demo' runs the same in one process"

# Regenerate the full lock: installs the top-level pins without the old lock, then freezes
# the venv. For a lock free of leftovers use `make distclean lock`, then `make setup`.
lock: $(VENV)/pyvenv.cfg
	@$(VPY) -m pip install --quiet --disable-pip-version-check -r $(REQ)
	@{ echo "# Full lock of .venv, generated by 'make lock' from requirements.txt with"; \
	  echo "# $$($(VPY) -c 'import platform; print("CPython", platform.python_version())') on $$(uname -m)."; \
	  echo "# Used as pip constraints (-c) by 'make setup'. Do not edit by hand."; \
	  $(VPY) -m pip freeze --all --exclude-editable | grep -v -E '^(pip|wheel)=='; } > $(LOCK).tmp
	@mv -f $(LOCK).tmp $(LOCK)
	@echo "lock: wrote $(LOCK) ($$(grep -c '==' $(LOCK)) pins)"

clean:
	rm -rf build install log $(STAMPS)

distclean: clean
	rm -rf $(VENV) .pytest_cache .ruff_cache .mypy_cache

FORCE:

# Re-record the golden bags of bags/golden/ (huhr golden regenerate) after an intended change of
# the controller's behaviour; it prints which outputs changed and by how much. Commit the result.
.PHONY: golden
golden: setup
	@cd $(ROOT) && HUHR_FRESH_DOMAIN=1 bash tools/in_env.sh huhr golden regenerate
