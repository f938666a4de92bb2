# jetfdi - one entry point.
#   make          build libengine, engine_sim and the Python package (.venv)
#   make test     everything above, then the C tests (cmocka), Python tests (pytest)
#                 and libfdi on an emulated Cortex-M4 (test-target)
#   make firmware the Cortex-M4 cross build of libfdi + generated model, with sizes
#   make test-sanitize  the C tests under ASan + UBSan
#   make fuzz     fdi_step fuzzed longer (make test runs fuzz-short, misra, cppcheck-fdi, no-heap)
#   make bench    benchmarks (not part of the tests; bench-fdi: fdi_step alone)
#   make demo     the default chain end to end: train, C, firmware on an emulated M4, report
#   make thesis   the thesis's chain (GP EGT models, fault tree) and its tables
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
# Headless Chromium checks the demo's report (make test-demo, tests/python/test_demo.py).
DEMO_DEB   := chromium
DEMO_STAMP := $(BUILD)/.demo-deps-ok
VENV_STAMP := $(VENV)/.installed

.PHONY: all deps engine venv test test-c test-py lint test-sanitize bench bench-deps bench-fdi demo thesis test-demo demo-residual-vector mutation clean \
        firmware test-target

all: engine venv

# ---- system packages -------------------------------------------------------
# $(call deb_install,PACKAGES[,APT OPTIONS]): install the missing ones.
define deb_install
@missing=""; for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
if [ -n "$$missing" ]; then \
  echo "installing Debian packages:$$missing"; \
  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $(2) $$missing; \
fi
@mkdir -p $(@D) && touch $@
endef

$(DEPS_STAMP):
	$(call deb_install,$(DEB_PACKAGES))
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
# in double (FDI_DOUBLE). FIXTURE_RV, the same with detection method
# residual_vector, goes through the same tests (test_fdi_golden_rv_*), and
# through the target and the checks in its own directories (RV_MAKE below).
# The runtime: the shared core (fdi.c) and one file per method, each compiled
# empty unless the generated header's FDI_USES_<METHOD> says the model uses it,
# with its header in libfdi/include; fdi_method.h and fdi_window.h are its
# internal headers (libfdi/README.md). Every file of the two directories: a new
# method's files need no line here.
FDI_INC     := -Ilibfdi/include
FDI_SRC     := $(sort $(wildcard libfdi/src/*.c))
FDI_HDR     := $(sort $(wildcard libfdi/include/*.h libfdi/src/*.h))
FIXTURE     ?= tests/data/bundle_small_w10.json
GEN         := $(BUILD)/gen/fixture
GEN_FILES   := $(GEN)/fdi_model.h $(GEN)/fdi_model.c $(GEN)/fdi_golden.h
# Every Python module that shapes the generated C or golden vectors is a
# prerequisite of them: codegen's modules and each jetfdi module they import,
# directly or not (the standard-day correction, normalisation, regimes, status,
# window, bundle fields, snapshot fields, the methods' specs...), listed from
# the sources' imports (tests/fdi/codegen_sources.py; every module of both
# packages if that cannot run), so no test compares against stale files.
CODEGEN_SRC := $(or $(shell $(PYTHON) tests/fdi/codegen_sources.py tests/fdi/flight_vectors.py 2>/dev/null),\
                 $(shell find codegen/src/jetfdi_codegen host_tools/src/jetfdi -name '*.py'))
FIXTURE_RV  ?= tests/data/bundle_rv_small.json
GEN_RV      := $(BUILD)/gen/rv
GEN_RV_FILES:= $(GEN_RV)/fdi_model.h $(GEN_RV)/fdi_model.c $(GEN_RV)/fdi_golden.h
FDI_TESTS   := $(BUILD)/tests/test_fdi_golden_float $(BUILD)/tests/test_fdi_golden_double \
               $(BUILD)/tests/test_fdi_golden_rv_float $(BUILD)/tests/test_fdi_golden_rv_double

$(GEN)/fdi_model.h: $(FIXTURE) $(CODEGEN_SRC) | $(VENV_STAMP)
	$(VENV)/bin/jetfdi codegen --bundle $(FIXTURE) --out-dir $(GEN) > /dev/null
$(GEN)/fdi_model.c $(GEN)/fdi_golden.h: $(GEN)/fdi_model.h
ifneq ($(GEN_RV),$(GEN)) # (RV_MAKE's GEN is GEN_RV: the rule above)
$(GEN_RV)/fdi_model.h: $(FIXTURE_RV) $(CODEGEN_SRC) | $(VENV_STAMP)
	$(VENV)/bin/jetfdi codegen --bundle $(FIXTURE_RV) --out-dir $(GEN_RV) > /dev/null
$(GEN_RV)/fdi_model.c $(GEN_RV)/fdi_golden.h: $(GEN_RV)/fdi_model.h
endif

# The golden test holds the generated hash to the content_sha256 the bundle file
# records, read here from the JSON (not through codegen).
sha256_of = $(shell $(PYTHON) -c 'import json, sys; print(json.load(open(sys.argv[1]))["content_sha256"])' $(1))

# $(call fdi_golden_test,generated directory,bundle,precision[,extra flags])
# The rv fixture's state limit is 1.5 KiB: signatures linear in the operating
# point (the trainer's choice at cruise) keep 18 sums a window, 1,028 B in float.
# STRICT_ALARM_EXACT (FIXTURE's and FIXTURE_RV's tests): these fixtures are
# known to put some bisected EGT exactly on an egt_models threshold, so the
# strict-alarm test must find one.
define fdi_golden_test
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(if $(filter double,$(3)),-DFDI_DOUBLE) $(FDI_INC) -I$(1) -Itests/fdi \
	  -DFDI_EXPECTED_HASH='"$(call sha256_of,$(2))"' $(4) \
	  $(FDI_SRC) $(1)/fdi_model.c tests/fdi/golden_check.c $< -lcmocka -lm $(SAN) -o $@
endef

$(BUILD)/tests/test_fdi_golden_rv_%: tests/fdi/test_fdi_golden.c tests/fdi/golden_check.c $(FDI_SRC) $(FDI_HDR) $(GEN_RV_FILES) | $(DEPS_STAMP)
	$(call fdi_golden_test,$(GEN_RV),$(FIXTURE_RV),$*,-DSTRICT_ALARM_EXACT -DFDI_STATE_LIMIT=1536u)
$(BUILD)/tests/test_fdi_golden_%: tests/fdi/test_fdi_golden.c tests/fdi/golden_check.c $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) | $(DEPS_STAMP)
	$(call fdi_golden_test,$(GEN),$(FIXTURE),$*,-DSTRICT_ALARM_EXACT)

# Every other fixture of tests/data (each shape a bundle can take: detection
# only by either method, each detection method with each isolation it pairs
# with, one phase, both phases, the scan, window 1; tests/data/README.md) is
# generated into $(BUILD)/gen/data/<fixture> and its golden test built with
# -Werror in float and double ($(BUILD)/golden/<fixture>/test_<precision>),
# run by test-c. GOLDEN_FLAGS_<fixture>: its test's extra flags (the state's
# limit: 1.5 KiB unless said; STRICT_ALARM_EXACT where an egt_models
# threshold is known to be hit exactly).
GOLDEN_DATA  := $(filter-out $(FIXTURE) $(FIXTURE_RV),$(sort $(wildcard tests/data/*.json)))
GOLDEN_NAMES := $(basename $(notdir $(GOLDEN_DATA)))
GOLDEN_DATA_TESTS := $(foreach n,$(GOLDEN_NAMES),$(BUILD)/golden/$(n)/test_float \
                       $(BUILD)/golden/$(n)/test_double)
GOLDEN_FLAGS_bundle_mixed := -DFDI_STATE_LIMIT=2048u
# the tracked fixture keeps each phase's baseline, its start and the inputs' mean too
GOLDEN_FLAGS_bundle_rv_tracked := -DFDI_STATE_LIMIT=2048u
golden_flags = $(or $(GOLDEN_FLAGS_$(1)),-DFDI_STATE_LIMIT=1536u)

# (a pattern rule's targets are made together: one codegen writes all three)
$(BUILD)/gen/data/%/fdi_model.h $(BUILD)/gen/data/%/fdi_model.c $(BUILD)/gen/data/%/fdi_golden.h: \
    tests/data/%.json $(CODEGEN_SRC) | $(VENV_STAMP)
	$(VENV)/bin/jetfdi codegen --bundle $< --out-dir $(BUILD)/gen/data/$* > /dev/null
GOLDEN_GEN_FILES := $(foreach n,$(GOLDEN_NAMES),$(addprefix $(BUILD)/gen/data/$(n)/,fdi_model.h \
                      fdi_model.c fdi_golden.h))
.SECONDARY: $(GOLDEN_GEN_FILES)
GOLDEN_DEPS = tests/fdi/test_fdi_golden.c tests/fdi/golden_check.c $(FDI_SRC) $(FDI_HDR) \
              $(BUILD)/gen/data/$*/fdi_model.h $(BUILD)/gen/data/$*/fdi_model.c \
              $(BUILD)/gen/data/$*/fdi_golden.h
.SECONDEXPANSION:
$(BUILD)/golden/%/test_float: $$(GOLDEN_DEPS) | $(DEPS_STAMP)
	$(call fdi_golden_test,$(BUILD)/gen/data/$*,tests/data/$*.json,float,$(call golden_flags,$*))
$(BUILD)/golden/%/test_double: $$(GOLDEN_DEPS) | $(DEPS_STAMP)
	$(call fdi_golden_test,$(BUILD)/gen/data/$*,tests/data/$*.json,double,$(call golden_flags,$*))

test-c: $(C_TEST_BINS) $(FDI_TESTS) $(GOLDEN_DATA_TESTS)
	@set -e; for t in $(C_TEST_BINS) $(FDI_TESTS) $(GOLDEN_DATA_TESTS); do echo "== $$t"; $$t; done

test-py: engine venv $(DEMO_STAMP)
	$(VENV)/bin/python -m pytest -q tests/python

PYCONF := host_tools/pyproject.toml
lint: venv
	$(VENV)/bin/ruff check --config $(PYCONF) host_tools codegen tests/python demo
	$(VENV)/bin/ruff format --config $(PYCONF) --check host_tools codegen tests/python demo
	$(VENV)/bin/mypy --config-file $(PYCONF) host_tools/src codegen/src demo

test: all test-c test-py lint test-target test-fdi-checks test-demo

# Sanitizer build in its own tree; fewer convergence points (ASan is ~3x slower).
test-sanitize: $(DEPS_STAMP)
	JETFDI_CONVERGENCE_POINTS=1000 $(MAKE) BUILD=$(BUILD)/sanitize OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" test-c

# ---- Cortex-M4 target ----------------------------------------------------------
# libfdi and the fixture model cross-built for a Cortex-M4F (float build, the
# default) and run on QEMU's mps2-an386 board (libfdi/target/mps2-an386/): the
# golden vectors (golden_check.c, as on the host), closed-loop engine_sim
# flights against the detector specification (flight_check.c) and the
# instructions of one fdi_step, counted with -icount (see timer.h). Output and
# the exit status go through semihosting. No libc start files, no stdio, no
# heap: only memset/memcpy/memcmp from newlib-nano and powf from libm.
TARGET_DEB   := gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
TARGET_STAMP := $(BUILD)/.target-deps-ok
FW           := $(BUILD)/firmware
FW_DIR       := libfdi/target/mps2-an386
ARM          := arm-none-eabi-
ICOUNT_SHIFT := 6
# -fno-math-errno: sqrtf is the FPU's VSQRT (correctly rounded, as the library's
# is), not a call that may set errno; nothing here reads errno.
ARM_CFLAGS   := -std=c99 -Wall -Wextra -Werror -pedantic -Os -g -mthumb -mcpu=cortex-m4 \
                -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffp-contract=off -fno-math-errno \
                -ffunction-sections -fdata-sections
ARM_LDFLAGS   = -nostartfiles --specs=nano.specs -T$(FW_DIR)/mps2-an386.ld -Wl,--gc-sections \
                -Wl,-Map,$@.map
FW_COMPILE    = $(ARM)gcc $(ARM_CFLAGS) $(FDI_INC) -I$(GEN) -I$(FW)/gen -Itests/fdi -I$(FW_DIR) -c $< -o $@
QEMU_RUN     := timeout 60 qemu-system-arm -M mps2-an386 -nographic -monitor none \
                -semihosting-config enable=on,target=native -icount shift=$(ICOUNT_SHIFT)

FW_BOARD_OBJ := $(patsubst $(FW_DIR)/%.c,$(FW)/obj/%.o,$(wildcard $(FW_DIR)/*.c))
FW_RT_OBJ    := $(patsubst libfdi/src/%.c,$(FW)/obj/%.o,$(FDI_SRC))
FW_FDI_OBJ   := $(FW_RT_OBJ) $(FW)/obj/fdi_model.o
FW_TEST_OBJ  := $(addprefix $(FW)/obj/,startup.o semihost.o print.o timer.o main.o \
                golden_check.o flight_check.o) $(FW_FDI_OBJ)
FW_MIN_OBJ   := $(addprefix $(FW)/obj/,startup.o semihost.o minimal.o) $(FW_FDI_OBJ)
FW_DEPS      := $(FDI_HDR) $(GEN_FILES) | $(TARGET_STAMP)

# Flights stepped on the target (engine_sim arguments); more can be added.
# FLIGHT_REFERENCE float32: their verdicts from the float32 specification (what
# the float build implements) instead of the double one, which it must then
# share (flight_vectors.py).
# FLIGHT_GLITCH_<flight>: tests/fdi/glitch.py's arguments, a sensor glitch put
# into the flight: takeoff_glitch_HT_eff's EGT 5 % high for 3 snapshots, 40
# before a real fault (the glitch's "unknown (sensor bias)" re-arms the
# isolation, which then names the fault: issue 27).
FLIGHTS := takeoff_HT_eff takeoff_none cruise_LC_flow cruise_none takeoff_glitch_HT_eff
FLIGHT_takeoff_HT_eff := --phase takeoff --fault HT_eff --severity 3 --onset 50
FLIGHT_takeoff_none   := --phase takeoff
FLIGHT_cruise_LC_flow := --phase cruise --fault LC_flow --severity 3 --onset 50
FLIGHT_cruise_none    := --phase cruise
FLIGHT_takeoff_glitch_HT_eff := --phase takeoff --fault HT_eff --severity 3 --onset 50
# the tracked build's: a fault small enough that its first alarm is the matched test's alone
# (the scan silent: that step pays for both; issue 29)
FLIGHT_cruise_LC_flow_small := --phase cruise --fault LC_flow --severity 0.1 --onset 50
FLIGHT_GLITCH_takeoff_glitch_HT_eff := --column T_lpt_K --first 10 --rows 3 --factor 1.05
FLIGHT_CSV := $(patsubst %,$(FW)/flights/%.csv,$(FLIGHTS))
FLIGHT_REFERENCE ?=
# The limits size_report.py enforces (make fails beyond them): FIXTURE's 8 KiB
# of runtime + models (its default); RV_MAKE's and SCAN_MAKE's FW_SIZE_RV.
# --report-only: the sizes are printed, a limit exceeded does not fail.
FW_SIZE_FLAGS ?=

$(TARGET_STAMP):
	$(call deb_install,$(TARGET_DEB),--no-install-recommends)

$(FW)/flights/%.csv: $(ENGINE_SIM) tests/fdi/glitch.py
	@mkdir -p $(@D)
	$(ENGINE_SIM) generate $(FLIGHT_$*) --n 100 --seed 7 --noise none \
	  $(if $(FLIGHT_GLITCH_$*),| $(PYTHON) tests/fdi/glitch.py $(FLIGHT_GLITCH_$*)) > $@.tmp \
	  && mv $@.tmp $@

$(FW)/gen/fdi_flights.h: tests/fdi/flight_vectors.py $(FLIGHT_CSV) $(FIXTURE) $(CODEGEN_SRC) | $(VENV_STAMP)
	$(VENV)/bin/python tests/fdi/flight_vectors.py --bundle $(FIXTURE) --out $@ \
	  $(if $(FLIGHT_REFERENCE),--reference $(FLIGHT_REFERENCE)) $(FLIGHT_CSV)

$(FW_RT_OBJ): $(FW)/obj/%.o: libfdi/src/%.c $(FW_DEPS)
	@mkdir -p $(@D)
	$(FW_COMPILE)
$(FW)/obj/fdi_model.o: $(GEN)/fdi_model.c $(FW_DEPS)
	@mkdir -p $(@D)
	$(FW_COMPILE)
$(FW)/obj/golden_check.o: tests/fdi/golden_check.c tests/fdi/golden_check.h $(FW_DEPS)
	@mkdir -p $(@D)
	$(FW_COMPILE) -DGOLDEN_NO_STDIO
$(FW)/obj/flight_check.o: tests/fdi/flight_check.c tests/fdi/flight_check.h $(FW)/gen/fdi_flights.h $(FW_DEPS)
	@mkdir -p $(@D)
	$(FW_COMPILE)
$(FW_BOARD_OBJ): $(FW)/obj/%.o: $(FW_DIR)/%.c $(wildcard $(FW_DIR)/*.h) tests/fdi/golden_check.h \
                 tests/fdi/flight_check.h $(FW_DEPS)
	@mkdir -p $(@D)
	$(FW_COMPILE) -DTIMER_ICOUNT_SHIFT=$(ICOUNT_SHIFT)

$(FW)/fdi_test.elf: $(FW_TEST_OBJ) $(FW_DIR)/mps2-an386.ld
	$(ARM)gcc $(ARM_CFLAGS) $(ARM_LDFLAGS) $(FW_TEST_OBJ) -lm -o $@
$(FW)/fdi_min.elf: $(FW_MIN_OBJ) $(FW_DIR)/mps2-an386.ld
	$(ARM)gcc $(ARM_CFLAGS) $(ARM_LDFLAGS) $(FW_MIN_OBJ) -lm -o $@

# Sizes: the runtime and model objects, and what a minimal image links.
firmware: $(FW)/fdi_min.elf $(FW)/fdi_test.elf
	@$(PYTHON) libfdi/target/size_report.py --tool-prefix $(ARM) --objects $(FW_RT_OBJ) \
	  --model-objects $(FW)/obj/fdi_model.o \
	  --image $(FW)/fdi_min.elf --map $(FW)/fdi_min.elf.map --state-symbol fdi_min_state \
	  --out $(FW)/size.txt $(FW_SIZE_FLAGS)

# The image under QEMU; its exit status is the verdict. QEMU writes the
# semihosting output to stderr. The instruction counts go to icount.txt.
# test-target runs it on FIXTURE, then on FIXTURE_RV (build/firmware-rv).
.PHONY: test-target-one test-target-rv firmware-rv test-target-scan test-fdi-checks-scan firmware-scan \
        test-target-tracked test-fdi-checks-tracked firmware-tracked
test-target: test-target-one test-target-rv test-target-scan test-target-tracked
test-target-one: firmware
	@set -o pipefail; $(QEMU_RUN) -kernel $(FW)/fdi_test.elf < /dev/null 2>&1 | tee $(FW)/qemu.log
	@{ echo "# $(QEMU_RUN) -kernel $(FW)/fdi_test.elf"; sed -n 's/^icount: //p' $(FW)/qemu.log; } \
	  > $(FW)/icount.txt

# The residual_vector fixture through the target's and the checks' rules, in
# its own directories. Its flights' verdicts are the float32 specification's:
# the float build is what flies on the M4, and on this noise-free bundle float
# and double disagree at take-off (libfdi/README.md, "float or double"). It
# isolates by signatures (issue 16); its references' tables (5.9 KB of
# model) and the signatures' walk take it past make firmware's 8 KiB, so the
# rv fixtures have their own limits instead, enforced: 10.5 KiB of runtime +
# models (rv fixture 10,332 B, scan fixture 10,512 B) and 1.5 KiB of fdi_state
# (1,028 B and 1,428 B). Issue 26 set 10 KiB; issue 29 took the walk out of
# fdi_step into fdi_isolate (+224 B: every step within its bound) and the scan's
# ring test into two stages (+64 B: 560 instructions off every scan step).
# FIXTURE_SCAN: the rv fixture's tables with the scan statistic (issue 26),
# through the target run and the libfdi checks as the rv fixture is.
FW_SIZE_RV := --text-limit 10752 --state-limit 1536
FIXTURE_SCAN ?= tests/data/bundle_rv_scan.json
SCAN_MAKE = $(MAKE) --no-print-directory FIXTURE=$(FIXTURE_SCAN) GEN=$(BUILD)/gen/scan \
          FW=$(BUILD)/firmware-scan FUZZ=$(BUILD)/fuzz-scan FDI_CHECK_OUT=$(BUILD)/checks-scan \
          FLIGHT_REFERENCE=float32 FW_SIZE_FLAGS="$(FW_SIZE_RV)"
test-target-scan:
	@$(SCAN_MAKE) test-target-one
test-fdi-checks-scan:
	@$(SCAN_MAKE) test-fdi-checks-one
firmware-scan:
	@$(SCAN_MAKE) firmware
# FIXTURE_TRACKED: the scan fixture with a tracker on each phase (issue 29: its
# baseline learnt from the first 20 snapshots, then followed at gain 0.05),
# through the target run and the checks; the tracker's code, its part of the
# state (a baseline, its start and the inputs' mean per phase: 1,628 B) and
# fdi_baseline are compiled for it alone (FDI_USES_TRACKER), so it has its
# own limits: FW_SIZE_TRACKED (14 KiB: 14,013 B of runtime + models with
# fdi_sensor_out, fdi_isolate and the matched test, whose directions are
# 1,280 B of the model's tables; 2 KiB of state, 1,628 B).
FW_SIZE_TRACKED := --text-limit 14848 --state-limit 2048
FIXTURE_TRACKED ?= tests/data/bundle_rv_tracked.json
TRACKED_MAKE = $(MAKE) --no-print-directory FIXTURE=$(FIXTURE_TRACKED) GEN=$(BUILD)/gen/tracked \
          FW=$(BUILD)/firmware-tracked FUZZ=$(BUILD)/fuzz-tracked FDI_CHECK_OUT=$(BUILD)/checks-tracked \
          FLIGHT_REFERENCE=float32 FW_SIZE_FLAGS="$(FW_SIZE_TRACKED)" \
          FLIGHTS="$(FLIGHTS) cruise_LC_flow_small"
test-target-tracked:
	@$(TRACKED_MAKE) test-target-one
test-fdi-checks-tracked:
	@$(TRACKED_MAKE) test-fdi-checks-one
firmware-tracked:
	@$(TRACKED_MAKE) firmware
RV_MAKE = $(MAKE) --no-print-directory FIXTURE=$(FIXTURE_RV) GEN=$(GEN_RV) FW=$(BUILD)/firmware-rv \
          FUZZ=$(BUILD)/fuzz-rv FDI_CHECK_OUT=$(BUILD)/checks-rv FLIGHT_REFERENCE=float32 \
          FW_SIZE_FLAGS="$(FW_SIZE_RV)"

test-target-rv:
	@$(RV_MAKE) test-target-one
firmware-rv:
	@$(RV_MAKE) firmware

# ---- libfdi checks: fuzzing, MISRA C:2012, cppcheck, no heap -----------------
# test-fdi-checks (part of `make test`):
#   fuzz-short    fdi_step under libFuzzer + ASan + UBSan (tests/fdi/fuzz_fdi_step.c),
#                 FUZZ_TIME seconds per precision; `make fuzz`: FUZZ_LONG_TIME each.
#                 The corpus grows in $(BUILD)/fuzz/corpus_<precision>, seeded with
#                 the all-zero input that walks every golden row, and one that
#                 walks them from state bytes of its own ("STATE"...); a finding is
#                 saved as $(BUILD)/fuzz/crash_<precision>-<sha1>.
#   misra         cppcheck --addon=misra on libfdi and the generated model: fails on a
#                 finding not in libfdi/misra-deviations.txt (libfdi/README.md) and
#                 on a deviation that no longer matches
#   cppcheck-fdi  cppcheck --enable=warning,style,performance,portability, clean
#   no-heap       the objects of libfdi + model (float, double) reference no heap function
FDI_CHECK_PACKAGES := clang cppcheck
FDI_CHECK_STAMP    := $(BUILD)/.fdi-check-deps-ok
FUZZ_CC        ?= clang
FUZZ_TIME      ?= 10
FUZZ_LONG_TIME ?= 300
FUZZ           := $(BUILD)/fuzz
FUZZ_FLAGS     := -std=c99 -pedantic -Wall -Wextra -Werror -g -O1 -ffp-contract=off \
                  -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# Bytes per snapshot record in fuzz_fdi_step.c: 3 + FDI_N_FIELDS * sizeof(fdi_real).
FUZZ_RECORD_float  := 59
FUZZ_RECORD_double := 115
CPPCHECK_FDI   := cppcheck --std=c99 --language=c --quiet --error-exitcode=1 $(FDI_INC) -I$(GEN) \
                  --template='{file}:{line}:{column}: {severity}: {id}: {message}\n{code}'
FDI_CHECK_OUT  ?= $(BUILD)
NOHEAP_DIR     := $(FDI_CHECK_OUT)/obj/fdi-noheap
NOHEAP_OBJ     := $(foreach p,float double,$(patsubst libfdi/src/%.c,$(NOHEAP_DIR)/$(p)/%.o,$(FDI_SRC)) \
                    $(NOHEAP_DIR)/$(p)/fdi_model.o)

.PHONY: test-fdi-checks test-fdi-checks-one test-fdi-checks-rv test-fdi-checks-tracked fuzz-short fuzz \
        misra cppcheck-fdi no-heap

$(FDI_CHECK_STAMP):
	@missing=""; for p in $(FDI_CHECK_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi
	@mkdir -p $(@D) && touch $@

# On FIXTURE, then on FIXTURE_RV (RV_MAKE: build/fuzz-rv, build/checks-rv).
test-fdi-checks: test-fdi-checks-one test-fdi-checks-rv test-fdi-checks-scan test-fdi-checks-tracked
test-fdi-checks-one: fuzz-short misra cppcheck-fdi no-heap
test-fdi-checks-rv:
	@$(RV_MAKE) test-fdi-checks-one

$(FUZZ)/fuzz_fdi_step_%: tests/fdi/fuzz_fdi_step.c $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) | $(FDI_CHECK_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) $(if $(filter double,$*),-DFDI_DOUBLE) $(FDI_INC) -I$(GEN) \
	  $(FDI_SRC) $(GEN)/fdi_model.c $< -lm -o $@

# $(call fdi_fuzz,precision,seconds)
define fdi_fuzz
	@echo "== fuzz fdi_step ($(1), $(2) s)"; mkdir -p $(FUZZ)/corpus_$(1); \
	len=$$(( $$(sed -n 's/^#define FDI_GOLDEN_ROWS //p' $(GEN)/fdi_golden.h) * $(FUZZ_RECORD_$(1)) )); \
	head -c $$len /dev/zero > $(FUZZ)/corpus_$(1)/golden-walk; \
	{ printf STATE; head -c $$len /dev/zero; } > $(FUZZ)/corpus_$(1)/state-bytes; \
	$(FUZZ)/fuzz_fdi_step_$(1) -max_total_time=$(2) -max_len=$$(( len + 8192 )) -timeout=10 \
	  -artifact_prefix=$(FUZZ)/crash_$(1)- $(FUZZ)/corpus_$(1) > $(FUZZ)/fuzz_$(1).log 2>&1 \
	  || { tail -n 40 $(FUZZ)/fuzz_$(1).log; echo "fuzz: a finding (log $(FUZZ)/fuzz_$(1).log)"; exit 1; }; \
	grep -E '^Done [0-9]+ runs' $(FUZZ)/fuzz_$(1).log
endef

fuzz-short: $(FUZZ)/fuzz_fdi_step_float $(FUZZ)/fuzz_fdi_step_double
	$(call fdi_fuzz,float,$(FUZZ_TIME))
	$(call fdi_fuzz,double,$(FUZZ_TIME))

fuzz: $(FUZZ)/fuzz_fdi_step_float $(FUZZ)/fuzz_fdi_step_double
	$(call fdi_fuzz,float,$(FUZZ_LONG_TIME))
	$(call fdi_fuzz,double,$(FUZZ_LONG_TIME))

# Both configurations (float, FDI_DOUBLE) are checked: cppcheck follows the #ifdefs.
# Its addon findings do not set the exit status: any output is a failure.
misra: $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) libfdi/misra-deviations.txt | $(FDI_CHECK_STAMP)
	@mkdir -p $(FDI_CHECK_OUT)
	@echo "== MISRA C:2012 (cppcheck --addon=misra) on $(FDI_SRC) $(FDI_HDR) $(GEN)/fdi_model.[ch]"
	@$(CPPCHECK_FDI) --addon=misra --enable=information --suppress=missingIncludeSystem \
	  --suppressions-list=libfdi/misra-deviations.txt $(FDI_SRC) $(GEN)/fdi_model.c 2> $(FDI_CHECK_OUT)/misra.txt; \
	rc=$$?; if [ $$rc != 0 ] || [ -s $(FDI_CHECK_OUT)/misra.txt ]; then cat $(FDI_CHECK_OUT)/misra.txt; \
	  echo "misra: findings beyond libfdi/misra-deviations.txt (rc $$rc)"; exit 1; fi
	@echo "misra: no finding beyond the deviations of libfdi/misra-deviations.txt"

cppcheck-fdi: $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) | $(FDI_CHECK_STAMP)
	@echo "== cppcheck --enable=warning,style,performance,portability on libfdi and the model"
	@$(CPPCHECK_FDI) --enable=warning,style,performance,portability --inline-suppr $(FDI_SRC) $(GEN)/fdi_model.c

# $(call noheap_cc,precision): one object of libfdi or the model
define noheap_cc
	@mkdir -p $(@D)
	$(CC) $(CFLAGS_) $(if $(filter double,$(1)),-DFDI_DOUBLE) $(FDI_INC) -I$(GEN) -c $< -o $@
endef
$(NOHEAP_DIR)/float/%.o: libfdi/src/%.c $(FDI_HDR) $(GEN_FILES)
	$(call noheap_cc,float)
$(NOHEAP_DIR)/double/%.o: libfdi/src/%.c $(FDI_HDR) $(GEN_FILES)
	$(call noheap_cc,double)
$(NOHEAP_DIR)/%/fdi_model.o: $(GEN)/fdi_model.c $(FDI_HDR) $(GEN_FILES)
	$(call noheap_cc,$*)

# (_GLOBAL_OFFSET_TABLE_ is the linker's, which -fPIC calls between the objects name.)
no-heap: $(NOHEAP_OBJ)
	@heap=$$(nm -uA $^ | grep -wE 'malloc|calloc|realloc|free|aligned_alloc|posix_memalign'); \
	if [ -n "$$heap" ]; then echo "no-heap: heap functions referenced:"; echo "$$heap"; exit 1; fi; \
	echo "no-heap: libfdi + model objects reference from outside only:" \
	  $$(comm -23 <(nm -u $^ | awk 'NF == 2 && $$2 != "_GLOBAL_OFFSET_TABLE_" {print $$2}' | sort -u) \
	              <(nm --defined-only $^ | awk 'NF == 3 {print $$3}' | sort -u))

# ---- benchmarks and demo -------------------------------------------------------
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(VENV_STAMP)
	$(VENV)/bin/python -m pip install -q -e 'host_tools[dev,bench]'
	@touch $@

bench: $(ENGINE_BENCH) $(BENCH_STAMP) engine bench-fdi
	$(ENGINE_BENCH)
	$(VENV)/bin/python host_tools/bench/gp_budget.py
	$(VENV)/bin/python host_tools/bench/compare_sr.py --seeds 5 --json $(BUILD)/compare_sr.json
	$(VENV)/bin/python host_tools/bench/small_data.py --out $(BUILD)/small_data
	$(VENV)/bin/python host_tools/bench/startup.py --json $(BUILD)/startup.json
	test -f $(BUILD)/demo/bundle.json || $(MAKE) demo  # the fleet's bundle is make demo's, tracked
	$(VENV)/bin/python host_tools/bench/fleet_scale.py --out $(BUILD)/bench
	$(VENV)/bin/python host_tools/bench/sensor_out.py --out $(BUILD)/bench
	$(VENV)/bin/python host_tools/bench/fleet_baselines.py --out $(BUILD)/bench

# fdi_step under callgrind (issue 9): instructions per step of the fixture
# model, statically linked, beside the arithmetic lower bound and the emlearn
# baselines (code size on x86-64 and Cortex-M4, instructions per inference,
# isolation accuracy); build/bench/fdi_step.md. valgrind (and the Cortex-M
# toolchain for the sizes) come with their own stamp, so make test never
# installs them; BENCH_ARM_PACKAGES= skips the Cortex-M sizes.
BENCH_DIR          := $(BUILD)/bench
BENCH_DEB_PACKAGES := valgrind
BENCH_ARM_PACKAGES ?= gcc-arm-none-eabi libnewlib-arm-none-eabi
BENCH_DEPS_STAMP   := $(BUILD)/.bench-deps-ok
BENCH_SEQS         := $(BENCH_DIR)/takeoff_HT_eff.csv $(BENCH_DIR)/cruise_HT_eff.csv
BENCH_CFLAGS       := -std=c99 -pedantic -O2 -g -Wall -Wextra -Werror -ffp-contract=off
BENCH_ARM_CC       ?= arm-none-eabi-gcc
BENCH_ARM_CFLAGS   := -std=c99 -pedantic -Os -mthumb -mcpu=cortex-m4 -mfloat-abi=hard \
                      -mfpu=fpv4-sp-d16 -Wall -Wextra -Werror -ffp-contract=off -fno-math-errno \
                      -ffunction-sections -fdata-sections
BENCH_ARM_LDFLAGS  := -specs=nosys.specs -Wl,--gc-sections
# emlearn's own code is not warning-clean under -Wextra (unused parameters,
# functions and variables, a range check that is always true): those only.
EMLEARN_NOWARN     := -Wno-unused-parameter -Wno-unused-variable -Wno-unused-function -Wno-type-limits
EMLEARN_INC         = $(shell $(VENV)/bin/python -c 'import emlearn; print(emlearn.includedir)')
BASELINES          := $(BENCH_DIR)/baselines
BENCH_H            := libfdi/bench/bench_csv.h libfdi/bench/baseline.h
BENCH_OBJ          := fdi fdi_model mlp_model rf_model
BENCH_X86_OBJ      := $(patsubst %,$(BENCH_DIR)/obj/x86/%.o,$(BENCH_OBJ))
BENCH_ARM          := $(patsubst %,$(BENCH_DIR)/obj/arm/%.o,$(BENCH_OBJ)) \
                      $(patsubst %,$(BENCH_DIR)/arm/%.elf,empty fdi mlp rf)
BENCH_BINS         := $(BENCH_DIR)/fdi_bench $(BENCH_DIR)/mlp_bench $(BENCH_DIR)/rf_bench

$(BENCH_DEPS_STAMP):
	$(call deb_install,$(BENCH_DEB_PACKAGES) $(BENCH_ARM_PACKAGES),--no-install-recommends)
bench-deps: $(BENCH_DEPS_STAMP)

$(BENCH_DIR)/%_HT_eff.csv: $(ENGINE_SIM)
	@mkdir -p $(@D)
	$(ENGINE_SIM) generate --phase $* --fault HT_eff --severity 3 --onset 50 --n 100 --seed 7 \
	  --noise none > $@.tmp && mv $@.tmp $@

$(BENCH_DIR)/fdi_bench: libfdi/bench/fdi_bench.c $(BENCH_H) $(FDI_SRC) $(FDI_HDR) $(GEN_FILES) | $(BENCH_DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BENCH_CFLAGS) -static $(FDI_INC) -I$(GEN) -Ilibfdi/bench $< $(FDI_SRC) $(GEN)/fdi_model.c \
	  -lm -o $@

# The baselines fitted on the bundle's isolation training sets, as C (and the
# isolation study for their accuracy).
$(BASELINES)/baselines.json $(BASELINES)/mlp_model.c $(BASELINES)/rf_model.c &: \
                             host_tools/bench/emlearn_baselines.py $(FIXTURE) \
                             host_tools/src/jetfdi/baselines.py host_tools/src/jetfdi/isolation_evaluation.py \
                             | $(BENCH_STAMP) $(ENGINE_SO)
	$(VENV)/bin/python $< --bundle $(FIXTURE) --out-dir $(BASELINES)

$(BENCH_DIR)/%_bench: libfdi/bench/baseline_bench.c $(BENCH_H) $(FDI_HDR) $(BASELINES)/%_model.c | $(BENCH_DEPS_STAMP)
	$(CC) $(BENCH_CFLAGS) $(EMLEARN_NOWARN) -static -I$(EMLEARN_INC) $(FDI_INC) -Ilibfdi/bench $< \
	  $(BASELINES)/$*_model.c -lm -o $@

# Objects for the code sizes: x86-64 with the benchmark's flags, Cortex-M4 -Os.
# fdi.o is the runtime as one object: its files' objects (obj/*/libfdi/)
# partially linked (-r).
$(BENCH_DIR)/obj/x86/libfdi/%.o: libfdi/src/%.c $(FDI_HDR) $(GEN_FILES)
	@mkdir -p $(@D)
	$(CC) $(BENCH_CFLAGS) $(FDI_INC) -I$(GEN) -c $< -o $@
$(BENCH_DIR)/obj/x86/fdi.o: $(patsubst libfdi/src/%.c,$(BENCH_DIR)/obj/x86/libfdi/%.o,$(FDI_SRC))
	$(CC) -r -nostdlib $^ -o $@
$(BENCH_DIR)/obj/x86/fdi_model.o: $(GEN)/fdi_model.c $(FDI_HDR) $(GEN_FILES)
	@mkdir -p $(@D)
	$(CC) $(BENCH_CFLAGS) $(FDI_INC) -I$(GEN) -c $< -o $@
$(BENCH_DIR)/obj/x86/%_model.o: $(BASELINES)/%_model.c $(BENCH_H)
	@mkdir -p $(@D)
	$(CC) $(BENCH_CFLAGS) $(EMLEARN_NOWARN) -I$(EMLEARN_INC) -Ilibfdi/bench -c $< -o $@
$(BENCH_DIR)/obj/arm/libfdi/%.o: libfdi/src/%.c $(FDI_HDR) $(GEN_FILES) | $(BENCH_DEPS_STAMP)
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(FDI_INC) -I$(GEN) -c $< -o $@
$(BENCH_DIR)/obj/arm/fdi.o: $(patsubst libfdi/src/%.c,$(BENCH_DIR)/obj/arm/libfdi/%.o,$(FDI_SRC))
	$(BENCH_ARM_CC) -r -nostdlib $^ -o $@
$(BENCH_DIR)/obj/arm/fdi_model.o: $(GEN)/fdi_model.c $(FDI_HDR) $(GEN_FILES) | $(BENCH_DEPS_STAMP)
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(FDI_INC) -I$(GEN) -c $< -o $@
$(BENCH_DIR)/obj/arm/%_model.o: $(BASELINES)/%_model.c $(BENCH_H) | $(BENCH_DEPS_STAMP)
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(EMLEARN_NOWARN) -I$(EMLEARN_INC) -Ilibfdi/bench -c $< -o $@
# Linked Cortex-M4 images of size_main.c (newlib, libm): each minus the empty one.
$(BENCH_DIR)/arm/empty.elf: libfdi/bench/size_main.c | $(BENCH_DEPS_STAMP)
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(BENCH_ARM_LDFLAGS) $< -lm -o $@
$(BENCH_DIR)/arm/fdi.elf: libfdi/bench/size_main.c $(BENCH_DIR)/obj/arm/fdi.o $(BENCH_DIR)/obj/arm/fdi_model.o
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(BENCH_ARM_LDFLAGS) -DSIZE_FDI $(FDI_INC) -I$(GEN) $^ -lm -o $@
$(BENCH_DIR)/arm/%.elf: libfdi/bench/size_main.c $(BENCH_DIR)/obj/arm/%_model.o
	@mkdir -p $(@D)
	$(BENCH_ARM_CC) $(BENCH_ARM_CFLAGS) $(BENCH_ARM_LDFLAGS) -DSIZE_BASELINE -Ilibfdi/bench $^ -lm -o $@

bench-fdi: $(BENCH_BINS) $(BENCH_X86_OBJ) $(BENCH_SEQS) | $(BENCH_DEPS_STAMP)
	@if command -v $(BENCH_ARM_CC) >/dev/null; then $(MAKE) --no-print-directory $(BENCH_ARM); \
	  else echo "no $(BENCH_ARM_CC): no Cortex-M4 sizes"; fi
	$(VENV)/bin/python host_tools/bench/fdi_step.py --bundle $(FIXTURE) --bench-dir $(BENCH_DIR) \
	  --sequences $(BENCH_SEQS) --out $(BENCH_DIR)/fdi_step.md \
	  --cflags "$(BENCH_CFLAGS) -static" --arm-cflags "$(BENCH_ARM_CFLAGS)"

# The thesis's chain on the built-in simulator: snapshot files from engine_sim,
# GP detection models of EGT (--detection-method egt_models) for both phases (cruise split into altitude x fuel-flow
# regimes) with thresholds for the default false-alarm budget from as many
# simulated healthy flights as it needs; the same formulas retuned for the
# default sensor noise (window 10); fault isolation (fault tree, one GP fault
# index per node, thresholds) trained on simulated sets and re-thresholded for
# the noise; then the thesis studies on each bundle as it ships (modelling
# error, minimum detectable faults, false alarms, the oracle, isolation
# confusion matrices beside the baselines), the two index losses compared,
# and the figures.
DEMO      := $(BUILD)/thesis
DEMO_JOBS ?= --restarts 2
thesis: all
	@mkdir -p $(DEMO)
	$(ENGINE_SIM) design > $(DEMO)/design.csv
	$(ENGINE_SIM) generate --phase takeoff --n 1520 --seed 1 --noise none > $(DEMO)/takeoff.csv
	$(ENGINE_SIM) generate --phase cruise --n 2400 --seed 2 --noise none > $(DEMO)/cruise.csv
	$(ENGINE_SIM) signatures --phase takeoff --severity 2 > $(DEMO)/signatures_takeoff.csv
	$(VENV)/bin/jetfdi train --data $(DEMO)/takeoff.csv $(DEMO)/cruise.csv --out $(DEMO)/bundle.json \
	  --detection-method egt_models --calibration simulator --sensor-noise none --isolation simulator \
	  $(DEMO_JOBS)
	$(VENV)/bin/jetfdi retune --bundle $(DEMO)/bundle.json --keep-constants --calibration simulator \
	  --sensor-noise default --window 10 --out $(DEMO)/bundle_noisy.json
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation.json --plots $(DEMO)/plots
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle_noisy.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation_noisy.json --plots $(DEMO)/plots
	$(VENV)/bin/python host_tools/bench/isolation_objectives.py --bundle $(DEMO)/bundle.json \
	  --out $(DEMO)/objectives > $(DEMO)/objectives.md
	$(VENV)/bin/python host_tools/bench/float_vs_double.py --bundle $(DEMO)/bundle.json \
	  --noise none --out $(DEMO)/float_vs_double.md > /dev/null
	$(VENV)/bin/python host_tools/bench/float_vs_double.py --bundle $(DEMO)/bundle_noisy.json \
	  --noise default --out $(DEMO)/float_vs_double_noisy.md > /dev/null
	$(MAKE) --no-print-directory demo-residual-vector
	$(VENV)/bin/python host_tools/bench/demo_tables.py --demo $(DEMO) > host_tools/RESULTS.md.tmp \
	  && mv host_tools/RESULTS.md.tmp host_tools/RESULTS.md
	$(VENV)/bin/python host_tools/bench/demo_tables.py --demo $(DEMO) --details > $(DEMO)/tables.md
	@echo "thesis outputs in $(DEMO)/ (bundle*.json, evaluation*.json, tables.md, plots/);"
	@echo "host_tools/RESULTS.md regenerated from them"

# make demo: the product's default chain end to end (demo/run_demo.py): simulate,
# train, retune for the default noise, generate the C, build the demo firmware
# (demo/firmware) and fly it on the host and on the emulated Cortex-M4, evaluate,
# and write the report (build/report/index.html and README.md), checked in
# headless Chromium. DATA="a.csv b.csv": the same chain on your snapshot files.
# DEMO_QUICK=1: fewer rows and sequences (what make test runs, test-demo).
$(DEMO_STAMP):
	$(call deb_install,$(DEMO_DEB),--no-install-recommends)
DEMO_ARGS = $(if $(DEMO_QUICK),--quick) $(if $(DATA),--data $(abspath $(DATA)))
demo: all $(TARGET_STAMP) $(DEMO_STAMP)
	$(VENV)/bin/python demo/run_demo.py $(DEMO_ARGS) --out $(BUILD)/demo --report $(BUILD)/report
# test-demo: the chain with quick settings, then on a user's files (another
# engine's noisy healthy rows: no fault labels, so it says what it cannot do).
DEMO_DATA := $(BUILD)/demo-data-input
test-demo: all $(TARGET_STAMP) $(DEMO_STAMP)
	$(VENV)/bin/python demo/run_demo.py --quick --out $(BUILD)/demo-quick \
	  --report $(BUILD)/report-quick
	@mkdir -p $(DEMO_DATA)
	$(ENGINE_SIM) generate --engine regional --phase takeoff --n 200 --seed 5 > $(DEMO_DATA)/takeoff.csv
	$(ENGINE_SIM) generate --engine regional --phase cruise --n 200 --seed 6 > $(DEMO_DATA)/cruise.csv
	$(VENV)/bin/python demo/run_demo.py --data $(DEMO_DATA)/takeoff.csv $(DEMO_DATA)/cruise.csv \
	  --out $(BUILD)/demo-data --report $(BUILD)/report-data

# Detection as it ships by default, by every sensor's residual (issue 15), on the
# same data: noise-free and retuned for the default noise, each evaluated beside
# both oracles. (The thesis chain above trains --detection-method egt_models: its
# tables are the thesis's.) Isolation here is by signatures (issue 16), evaluated
# beside the baselines as the tree is above; make demo's tables come after it.
demo-residual-vector: all
	@mkdir -p $(DEMO)
	@test -f $(DEMO)/takeoff.csv || $(ENGINE_SIM) generate --phase takeoff --n 1520 --seed 1 --noise none > $(DEMO)/takeoff.csv
	@test -f $(DEMO)/cruise.csv || $(ENGINE_SIM) generate --phase cruise --n 2400 --seed 2 --noise none > $(DEMO)/cruise.csv
	$(VENV)/bin/jetfdi train --data $(DEMO)/takeoff.csv $(DEMO)/cruise.csv --out $(DEMO)/bundle_rv.json \
	  --calibration simulator --sensor-noise none --isolation simulator --isolation-method signatures
	$(VENV)/bin/jetfdi retune --bundle $(DEMO)/bundle_rv.json --keep-constants --calibration simulator \
	  --sensor-noise default --window 10 --out $(DEMO)/bundle_rv_noisy.json
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle_rv.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation_rv.json > /dev/null
	$(VENV)/bin/jetfdi evaluate --bundle $(DEMO)/bundle_rv_noisy.json --simulate --sequences 200 \
	  --out $(DEMO)/evaluation_rv_noisy.json > /dev/null
	$(VENV)/bin/python host_tools/bench/unknown_rates.py --bundle $(DEMO)/bundle_rv.json --noise none \
	  --sequences 40 --healthy-sequences 1500 --out $(DEMO)/unknown_rates.json
	$(VENV)/bin/python host_tools/bench/unknown_rates.py --bundle $(DEMO)/bundle_rv_noisy.json \
	  --noise default --sequences 40 --healthy-sequences 1500 --out $(DEMO)/unknown_rates_noisy.json

# Would the tests notice? Small plausible bugs, one at a time, each with the
# tests that should catch it (host_tools/bench/mutation.py); prints the kill
# rate. It edits the working tree one file at a time and restores it: run it on
# a clean tree.
mutation: all
	$(VENV)/bin/python host_tools/bench/mutation.py --out $(BUILD)/mutation.json

clean:
	rm -rf $(BUILD)
