# lfd_actions: set-up, build, tests, demo and benchmarks.
#   make demo   install and build what is missing, then run the main job headless
#   make test   install and build what is missing, then run every test
# Both are idempotent: stamps in .build/ remember what is done.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
STAMPS := $(ROOT)/.build
VENV := $(ROOT)/.venv
PYTHON := $(VENV)/bin/python

BUILD_INPUTS := package.xml CMakeLists.txt setup.py $(wildcard msg/* srv/* action/* scripts/* launch/* test/ros/*) \
	$(shell find compat -type f 2>/dev/null)

.PHONY: setup build test demo bench lint clean

setup: $(STAMPS)/venv

build: $(STAMPS)/build $(STAMPS)/kernels

$(STAMPS)/apt: apt-packages.txt tools/install_apt.sh
	@mkdir -p $(STAMPS)
	@tools/install_apt.sh
	@touch $@

$(STAMPS)/venv: requirements.txt requirements-dev.txt $(STAMPS)/apt
	@test -x $(PYTHON) || /usr/bin/python3 -m venv --system-site-packages $(VENV)
	@echo "Installing Python requirements into .venv"
	@$(PYTHON) -m pip install -q --disable-pip-version-check -r requirements.txt -r requirements-dev.txt 2>&1 \
		| { grep -v "is ignored: it is neither a file nor a directory" || true; }
	@touch $@

$(STAMPS)/build: $(STAMPS)/venv tools/build_workspace.sh tools/link_package.sh $(BUILD_INPUTS)
	@echo "Building the catkin workspace in .ws (log: .ws/build.log)"
	@tools/build_workspace.sh
	@touch $@

# The compiled kernels go into numba's disk cache now, not at the first
# classification (see tools/warm_kernels.py).
$(STAMPS)/kernels: $(STAMPS)/build tools/warm_kernels.py $(shell find src/lfd_actions -name '*.py')
	@source $(ROOT)/.ws/devel/setup.bash && $(PYTHON) tools/warm_kernels.py
	@touch $@

# The pure core's run under Python 3.8 needs neither the venv nor the catkin
# workspace: it starts first, niced, and takes the core the build leaves idle.
test:
	@mkdir -p $(STAMPS) && tools/unit_py38.sh --start $(STAMPS)/pytest38.log
	@$(MAKE) -s --no-print-directory build || { tools/unit_py38.sh --stop $(STAMPS)/pytest38.log; exit 1; }
	@LFD_PY38_LOG=$(STAMPS)/pytest38.log ./env.sh tools/run_tests.sh

demo: build
	@./env.sh tools/run_demo.sh

lint: build
	@./env.sh tools/lint.sh

# The peers get a venv of their own: aeon 1.6.0 needs numba < 0.64 (and so an
# older numpy), which would silently downgrade the runtime pins in .venv.
BENCH_VENV := $(ROOT)/.venv-bench

$(STAMPS)/bench-venv: requirements-bench.txt $(STAMPS)/venv
	@test -x $(BENCH_VENV)/bin/python || /usr/bin/python3 -m venv $(BENCH_VENV)
	@echo "Installing the benchmark's peers (requirements-bench.txt) into .venv-bench"
	@$(BENCH_VENV)/bin/python -m pip install -q --disable-pip-version-check -r requirements-bench.txt 2>&1 \
		| { grep -v "is ignored: it is neither a file nor a directory" || true; }
	@touch $@

# LeRobot's reader, which checks what export_dataset writes (benchmarks/bench_export.py),
# in a venv of its own too: lerobot 0.4.4 pins torch and numpy of its own, and
# the exporter never imports it. LEROBOT_VENV=DIR uses an existing one.
LEROBOT_VENV ?= $(ROOT)/.venv-lerobot
export LEROBOT_VENV

$(STAMPS)/lerobot-venv: requirements-lerobot.txt $(STAMPS)/venv
	@test -x $(LEROBOT_VENV)/bin/python || /usr/bin/python3 -m venv $(LEROBOT_VENV)
	@echo "Installing LeRobot's reader (requirements-lerobot.txt) into $(LEROBOT_VENV)"
	@$(LEROBOT_VENV)/bin/python -m pip install -q --disable-pip-version-check -r requirements-lerobot.txt 2>&1 \
		| { grep -v "is ignored: it is neither a file nor a directory" || true; }
	@touch $@

bench: build $(STAMPS)/bench-venv $(STAMPS)/lerobot-venv
	@./env.sh tools/run_bench.sh

clean:
	rm -rf .ws .build
