# jetfdi - one entry point.
#   make          build libengine, engine_sim and the Python package (.venv)
#   make test     everything above, then the C tests (cmocka) and Python tests (pytest)
#   make test-sanitize  the C tests under ASan + UBSan
#   make bench    benchmarks (not part of the tests)
#   make demo     the whole chain on the built-in simulator
# Missing Debian packages are installed with apt-get (as root, or via sudo).

SHELL := /bin/bash
.DEFAULT_GOAL := all

BUILD   ?= build
VENV    ?= .venv
PYTHON  ?= python3
CC      ?= gcc
CXX     ?= g++

DEB_PACKAGES := libeigen3-dev libcmocka-dev pkg-config
EIGEN_INC    := /usr/include/eigen3

OPT      ?= -O2
# -ffp-contract=off: no FMA contraction, so results do not depend on the target's FMA.
COMMON   := $(OPT) -g -Wall -Wextra -Werror -ffp-contract=off -fPIC $(SAN)
CFLAGS_  := -std=c99 -pedantic $(COMMON)
CXXFLAGS_:= -std=c++17 $(COMMON) -Wshadow -I$(EIGEN_INC) -DEIGEN_NO_MALLOC -DEIGEN_MPL2_ONLY
INC      := -Ilibengine/include -Ilibengine/src

ENGINE_SRC := $(wildcard libengine/src/*.cpp)
ENGINE_OBJ := $(patsubst libengine/src/%.cpp,$(BUILD)/obj/libengine/%.o,$(ENGINE_SRC))
ENGINE_A   := $(BUILD)/lib/libengine.a
ENGINE_SO  := $(BUILD)/lib/libengine.so
ENGINE_SIM := $(BUILD)/bin/engine_sim
ENGINE_BENCH := $(BUILD)/bin/engine_bench

C_TESTS_C   := $(wildcard tests/c/test_*.c)
C_TESTS_CXX := $(wildcard tests/c/test_*.cpp)
C_TEST_BINS := $(patsubst tests/c/%.c,$(BUILD)/tests/%,$(C_TESTS_C)) \
               $(patsubst tests/c/%.cpp,$(BUILD)/tests/%,$(C_TESTS_CXX))

DEPS_STAMP := $(BUILD)/.deps-ok
VENV_STAMP := $(VENV)/.installed

.PHONY: all deps engine venv test test-c test-py lint test-sanitize bench demo clean

all: engine venv

# ---- system packages -------------------------------------------------------
$(DEPS_STAMP):
	@missing=""; for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi
	@mkdir -p $(@D) && touch $@
deps: $(DEPS_STAMP)

# ---- libengine ---------------------------------------------------------------
$(BUILD)/obj/libengine/%.o: libengine/src/%.cpp libengine/include/engine.h $(wildcard libengine/src/*.hpp) | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS_) $(INC) -c $< -o $@

$(ENGINE_A): $(ENGINE_OBJ)
	@mkdir -p $(@D)
	ar rcs $@ $^

# Linked to a temporary name and renamed: a process that has the library
# mapped (a running trainer) keeps its copy instead of seeing it rewritten.
$(ENGINE_SO): $(ENGINE_OBJ)
	@mkdir -p $(@D)
	$(CXX) -shared $(SAN) -o $@.tmp $^ -lm && mv -f $@.tmp $@

$(ENGINE_SIM): libengine/cli/engine_sim.c $(ENGINE_A)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(INC) $< $(ENGINE_A) -lstdc++ -lm $(SAN) -o $@

$(ENGINE_BENCH): libengine/bench/engine_bench.c $(ENGINE_A)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(INC) $< $(ENGINE_A) -lstdc++ -lm $(SAN) -o $@

engine: $(ENGINE_A) $(ENGINE_SO) $(ENGINE_SIM)

# ---- Python package ----------------------------------------------------------
$(VENV_STAMP): host_tools/pyproject.toml codegen/pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install -q --upgrade pip
	$(VENV)/bin/python -m pip install -q -e 'host_tools[dev]' -e codegen
	@touch $@
venv: $(VENV_STAMP)

# ---- tests -------------------------------------------------------------------
$(BUILD)/tests/%: tests/c/%.c tests/c/test_util.h $(ENGINE_A)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(INC) $< $(ENGINE_A) -lcmocka -lstdc++ -lm $(SAN) -o $@

# C++ tests may look inside the simulator (elements, solver); malloc is wrapped
# so a test can count heap use during a solve.
$(BUILD)/tests/%: tests/c/%.cpp tests/c/test_util.h $(ENGINE_A)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS_) $(INC) $< $(ENGINE_A) -lcmocka -lm $(SAN) \
	  -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc -o $@

# ---- libfdi and generated code ----------------------------------------------
# The fixture bundle (a short training of both phases with isolation) is
# generated into C; libfdi is tested against its golden vectors in float and
# in double (FDI_DOUBLE).
FDI_INC     := -Ilibfdi/include
FDI_SRC     := libfdi/src/fdi.c
FDI_HDR     := libfdi/include/fdi.h libfdi/include/fdi_types.h
FIXTURE     ?= tests/data/bundle_small.json
GEN         := $(BUILD)/gen/fixture
GEN_FILES   := $(GEN)/fdi_model.h $(GEN)/fdi_model.c $(GEN)/fdi_golden.h
CODEGEN_SRC := $(wildcard codegen/src/jetfdi_codegen/*.py) host_tools/src/jetfdi/detector.py
FDI_TESTS   := $(BUILD)/tests/test_fdi_golden_float $(BUILD)/tests/test_fdi_golden_double

$(GEN)/fdi_model.h: $(FIXTURE) $(CODEGEN_SRC) | $(VENV_STAMP)
	$(VENV)/bin/jetfdi codegen --bundle $(FIXTURE) --out-dir $(GEN) > /dev/null
$(GEN)/fdi_model.c $(GEN)/fdi_golden.h: $(GEN)/fdi_model.h

$(BUILD)/tests/test_fdi_golden_%: tests/fdi/test_fdi_golden.c tests/fdi/golden_check.c $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(if $(filter double,$*),-DFDI_DOUBLE) $(FDI_INC) -I$(GEN) -Itests/fdi \
	  $(FDI_SRC) $(GEN)/fdi_model.c tests/fdi/golden_check.c $< -lcmocka -lm $(SAN) -o $@

test-c: $(C_TEST_BINS) $(FDI_TESTS)
	@set -e; for t in $(C_TEST_BINS) $(FDI_TESTS); do echo "== $$t"; $$t; done

test-py: engine venv
	$(VENV)/bin/python -m pytest -q tests/python

PYCONF := host_tools/pyproject.toml
lint: venv
	$(VENV)/bin/ruff check --config $(PYCONF) host_tools codegen tests/python
	$(VENV)/bin/ruff format --config $(PYCONF) --check host_tools codegen tests/python
	$(VENV)/bin/mypy --config-file $(PYCONF) host_tools/src codegen/src

test: all test-c test-py lint

# Sanitizer build in its own tree; fewer convergence points (ASan is ~3x slower).
test-sanitize: $(DEPS_STAMP)
	JETFDI_CONVERGENCE_POINTS=1000 $(MAKE) BUILD=$(BUILD)/sanitize OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" test-c

# ---- benchmarks and demo -------------------------------------------------------
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(VENV_STAMP)
	$(VENV)/bin/python -m pip install -q -e 'host_tools[dev,bench]'
	@touch $@

bench: $(ENGINE_BENCH) $(BENCH_STAMP) engine
	$(ENGINE_BENCH)
	$(VENV)/bin/python host_tools/bench/gp_budget.py
	$(VENV)/bin/python host_tools/bench/compare_sr.py --seeds 5 --json $(BUILD)/compare_sr.json
	$(VENV)/bin/python host_tools/bench/small_data.py --out $(BUILD)/small_data

# The chain on the built-in simulator: snapshot files from engine_sim, GP
# detection models for both phases (cruise split into altitude x fuel-flow
# regimes) with thresholds for the default false-alarm budget from as many
# simulated healthy flights as it needs; the same formulas retuned for the
# default sensor noise (window 10); fault isolation (fault tree, one GP fault
# index per node, thresholds) trained on simulated sets and re-thresholded for
# the noise; then the thesis studies on each bundle as it ships (modelling
# error, minimum detectable faults, false alarms, the oracle, isolation
# confusion matrices beside the baselines), the two index losses compared,
# and the figures.
DEMO      := $(BUILD)/demo
DEMO_JOBS ?= --restarts 2
demo: all
	@mkdir -p $(DEMO)
	$(ENGINE_SIM) design > $(DEMO)/design.csv
	$(ENGINE_SIM) generate --phase takeoff --n 1520 --seed 1 --noise none > $(DEMO)/takeoff.csv
	$(ENGINE_SIM) generate --phase cruise --n 2400 --seed 2 --noise none > $(DEMO)/cruise.csv
	$(ENGINE_SIM) signatures --phase takeoff --severity 2 > $(DEMO)/signatures_takeoff.csv
	$(VENV)/bin/jetfdi train --data $(DEMO)/takeoff.csv $(DEMO)/cruise.csv --out $(DEMO)/bundle.json \
	  --calibration simulator --sensor-noise none --isolation simulator $(DEMO_JOBS)
	$(VENV)/bin/jetfdi retune --bundle $(DEMO)/bundle.json --keep-constants --calibration simulator \
	  --sensor-noise default --window 10 --out $(DEMO)/bundle_noisy.json
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation.json --plots $(DEMO)/plots
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle_noisy.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation_noisy.json --plots $(DEMO)/plots
	$(VENV)/bin/python host_tools/bench/isolation_objectives.py --bundle $(DEMO)/bundle.json \
	  --out $(DEMO)/objectives > $(DEMO)/objectives.md
	$(VENV)/bin/python host_tools/bench/demo_tables.py --demo $(DEMO) > $(DEMO)/tables.md
	@echo "demo outputs in $(DEMO)/ (bundle.json, bundle_noisy.json, evaluation*.json, tables.md, plots/)"

clean:
	rm -rf $(BUILD)
