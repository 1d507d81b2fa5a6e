# The two commands a new user runs (see README.md):
#   make sil    the paper's scenario with all three controllers, comparison table and figures
#   make test   everything: native unit tests, the same under ASan+UBSan, lint, firmware cross build, pytest
# Each target installs what it needs (tools/setup.sh) and builds what it uses.

SHELL := /bin/bash
MAKEFLAGS += --no-print-directory
.SHELLFLAGS := -eu -o pipefail -c
JOBS ?= $(shell nproc)
VENV := .venv
PY := $(VENV)/bin/python
# The vehicle of make firmware, tune and sil (firmware/vehicles/NAME.ini).
VEHICLE ?= kaxan
CTEST_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

.PHONY: debug all setup native native-asan native-release test test-c test-asan test-py test-fuzz test-target test-pil pil flash fuzz firmware firmware-vehicles \
        lint sil sil-ablation hil tune tradeoff campaign bench soak mutate mutate-check clean help

all: native

help:
	@echo "make sil        paper_helix and direction_change for hsmc, sta, pid (Release): tables + figures in build/sil/ (VEHICLE=NAME: build/sil-NAME/)"
	@echo "make test       all tests (native, ASan+UBSan, lint, firmware build, Python)"
	@echo "make sil-ablation  truth feedback / INS only / INS+KF / no dead-zone compensation"
	@echo "make hil        rig-less HIL (rov_board on a pty, emulated motors, lockstep): build/hil/"
	@echo "make tune       rov-tune hsmc, sta, pid (same budget) -> build/tune/gains.ini (VEHICLE=NAME: build/tune-NAME/)"
	@echo "make tradeoff   HSMC and PID tuned at 5 weights of chattering: IAE vs tv_volts -> build/tradeoff/"
	@echo "make campaign   robustness study (1,020 runs) + report -> build/campaigns/"
	@echo "make firmware   Cortex-M4F image build/cortex-m4f/ + size report (VEHICLE=NAME: that vehicle's)"
	@echo "make firmware-vehicles  every vehicle's image within the budgets: build/cortex-m4f/vehicles/"
	@echo "make fuzz       libFuzzer targets, FUZZ_SECONDS each (default 60)"
	@echo "make pil        firmware image in QEMU against the HIL host (lockstep), vs native HIL"
	@echo "make flash      program the board through an ST-Link with OpenOCD (docs/target.md)"
	@echo "make debug      gdb-multiarch on the image in QEMU; BOARD=1: on the board via OpenOCD"
	@echo "make lint       cppcheck and clang-tidy (part of make test; a finding fails)"
	@echo "make bench      benchmarks -> build/bench/results.json"
	@echo "make soak       1 h SIL per controller at 200 Hz: no false sensor-fault detection"
	@echo "make mutate     planted bugs: curated C mutants + mutmut on rovhil -> build/mutate/report.md"
	@echo "make clean      remove build/ (keeps .venv)"

setup:
	@tools/setup.sh

native: setup
	cmake --preset native >/dev/null
	cmake --build build/native -j $(JOBS)

native-release: setup
	cmake --preset native-release >/dev/null
	cmake --build build/native-release -j $(JOBS)

native-asan: setup
	cmake --preset native-asan >/dev/null
	cmake --build build/native-asan -j $(JOBS)

test-c: native
	ctest --test-dir build/native --output-on-failure -j $(JOBS)

test-asan: native-asan
	$(CTEST_ENV) ctest --test-dir build/native-asan --output-on-failure -j $(JOBS)

# pytest exits 5 when it collected no test: that is a failure here, as any non-zero code is.
test-py: native
	$(PY) -m pytest -c hil_host/pyproject.toml --rootdir . tests/python

# libFuzzer smoke run (5 s per target); `make fuzz` runs each for FUZZ_SECONDS (default 60).
test-fuzz: setup
	tools/fuzz.sh 5

# The core's unit tests cross-compiled for Cortex-M4F, run in QEMU (netduinoplus2 = STM32F405),
# and a check that a failing assertion or a fault on target fails the run.
test-target: setup
	tools/target/run_target_tests.sh
	tools/target/run_target_tests.sh --check-failure

# Processor-in-the-loop: the real image in QEMU against rov-hil in lockstep, compared with the
# native lockstep HIL run (short in make test; `make pil` for the full scenario).
test-pil: setup native
	tools/target/pil.sh --compare --duration 2

pil: setup native
	tools/target/pil.sh --compare

# gdb-multiarch on the firmware: in QEMU (default; the image halted at reset), or on a real
# board through OpenOCD's GDB server with BOARD=1 (docs/target.md, "Debugging").
debug: setup
	tools/target/debug.sh $(if $(BOARD),--board)

flash: firmware
	tools/setup.sh openocd
	openocd -f interface/stlink.cfg -f target/stm32f4x.cfg \
	  -c "program build/cortex-m4f/rov_fw.elf verify reset exit"

test: test-c test-asan lint mutate-check firmware firmware-vehicles test-target test-pil test-py test-fuzz
	@echo "make test: all test suites passed"

fuzz: setup
	tools/fuzz.sh $(or $(FUZZ_SECONDS),60)

# VEHICLE=NAME: the image of firmware/vehicles/NAME.ini (default kaxan; docs/target.md).
firmware: setup
	cmake --preset cortex-m4f -DROV_VEHICLE=$(VEHICLE) >/dev/null
	cmake --build build/cortex-m4f -j $(JOBS)
	@tools/size_report.sh build/cortex-m4f
	@tail -n 1 build/cortex-m4f/stack_report.txt

# Every vehicle's image within the budgets: build/cortex-m4f/vehicles/sizes.md (seconds per
# vehicle after make firmware: only the vehicle table differs).
firmware-vehicles: firmware
	JOBS=$(JOBS) tools/target/firmware_vehicles.sh

lint: setup native
	tools/lint.sh

# MCAP=1: also run.mcap per run (rov-export mcap), for Foxglove. VEHICLE=NAME (not kaxan): the
# same for that vehicle on its default gains, in build/sil-NAME/ (tools/sil.sh).
sil: native-release
	MCAP=$(or $(MCAP),0) VEHICLE=$(VEHICLE) tools/sil.sh

sil-ablation: native
	tools/sil_ablation.sh

# Fair tuning: rov-tune for hsmc, sta and pid with the same objective, budget and seeds.
# The committed gains (hil_host/campaigns/gains/tuned.ini, used by make sil) came from this.
# Two stages, the same for every controller (docs/campaigns.md, "rov-tune"): a global search
# of 6 grouped gains around the documented defaults, then a local search of 9 (x-y, heave and
# yaw apart) around stage 1's result, by TPE and by CMA-ES, keeping the lower J.
# Result: build/tune/gains.ini (copy it to hil_host/campaigns/gains/tuned.ini to use it).
# The studies are stored in build/tune/study.db: an interrupted make tune resumes (rov-tune
# --storage, docs/campaigns.md); delete the file for a fresh search.
# VEHICLE=NAME (not kaxan): the same for that vehicle (rov-tune --vehicle) in build/tune-NAME/,
# starting from the vehicle's defaults, or from docs/tuning/NAME/start.ini if there is one (the
# three controllers' common starting point, so a re-run repeats the tuning rather than
# refining it); its gains go into the [gains] of firmware/vehicles/NAME.ini, the vehicle's
# default gains (docs/tuning/README.md). A 6-DOF vehicle's roll and pitch gains are in the
# search space and its J has an attitude term (rov-tune).
# TUNE_BUDGET1, TUNE_BUDGET2: the stages' budgets (SIL evaluations per controller and
# sampler); lower ones only for a run labelled reduced.
TUNE_BUDGET1 ?= 240
TUNE_BUDGET2 ?= 600
TUNE_OUT := build/tune$(if $(filter-out kaxan,$(VEHICLE)),-$(VEHICLE))
TUNE_VEHICLE := $(if $(filter-out kaxan,$(VEHICLE)),--vehicle $(VEHICLE))
TUNE_START := $(if $(TUNE_VEHICLE),$(wildcard docs/tuning/$(VEHICLE)/start.ini))
# The Release rov_sil: the same results as the Debug build bit for bit, about 3.5 times faster.
TUNE_SIL := --rov-sil build/native-release/bin/rov_sil
tune: native-release
	$(VENV)/bin/rov-tune --controller all $(TUNE_SIL) $(TUNE_VEHICLE) --budget $(TUNE_BUDGET1) \
	  $(if $(TUNE_START),--start $(TUNE_START)) --out $(TUNE_OUT)/stage1 --storage sqlite:///$(TUNE_OUT)/study.db
	$(VENV)/bin/rov-tune --controller all $(TUNE_SIL) $(TUNE_VEHICLE) --start $(TUNE_OUT)/stage1/gains.ini \
	  --grouping axes --span 4 --budget $(TUNE_BUDGET2) --sampler tpe,cmaes --out $(TUNE_OUT) \
	  --storage sqlite:///$(TUNE_OUT)/study.db

# Tracking against smoothness (docs/results.md): HSMC and PID re-tuned (stage 2) for five
# weights of tv_volts in the objective; table and figure in build/tradeoff/. About 20 min.
tradeoff: native
	$(VENV)/bin/python tools/tradeoff.py --out build/tradeoff

# The robustness study of docs/campaigns.md (1,020 runs on a Dask LocalCluster) and its report.
# Results are resumable (a re-run skips finished runs); the directory is named by the gains
# file and the rov_sil binary so a report never mixes runs of different gains or firmware.
campaign: native
	@id=$$(cat hil_host/campaigns/gains/tuned.ini build/native/bin/rov_sil | sha256sum | cut -c1-12); \
	  out=build/campaigns/robustness-$$id; \
	  $(VENV)/bin/rov-campaign run hil_host/campaigns/robustness.toml --out $$out.parquet && \
	  $(VENV)/bin/rov-campaign report $$out.parquet --out $${out}_report

# Rig-less HIL: rov_board on a pty, emulated motor drivers, lockstep; build/hil/<controller>/.
hil: native
	tools/hil.sh

bench: native-release
	tools/bench.sh

# One hour of SIL at 200 Hz per controller with noisy sensors: no sensor fault may be detected
# (docs/nav.md section 10). Not part of make test; SOAK_SECONDS shortens it.
soak: native
	tools/soak.sh $(or $(SOAK_SECONDS),3600)

# Do the tests catch planted bugs? The curated C mutants of tools/mutants.toml, one at a time on
# a scratch copy of the tree (build/mutate/tree), against the C tests; then mutmut on the rovhil
# modules that compute results. Table, scores: build/mutate/report.md (docs/testing.md).
# Not part of make test (about 20 min on 2 cores). mutate-check: do all mutants still apply?
mutate: setup
	$(PY) tools/mutate.py

mutate-check: setup
	$(PY) tools/mutate.py --check

clean:
	rm -rf build
