# Thin wrapper over CMake (neovim-style). Every target bootstraps first.
BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
DURATION ?= 0
CMAKE_FLAGS ?=

PREFIX ?= /usr/local
DESTDIR ?=

.PHONY: all bootstrap build demo view test bench clean install package fuzz test-asan test-tsan

all: build

bootstrap:
	@scripts/bootstrap.sh

$(BUILD_DIR)/build.ninja: | bootstrap
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DFOVEA_WERROR=ON $(CMAKE_FLAGS)

build: bootstrap $(BUILD_DIR)/build.ninja
	cmake --build $(BUILD_DIR)

# Starts fovead with the synthetic tracker in a private runtime folder and
# shows live raw and filtered gaze. Ctrl-C stops; DURATION=N stops after N s.
demo: build
	@scripts/demo.sh $(DURATION)

# The reference renderer live against the synthetic tracker (SCENE=room|terrain).
view: build
	@scripts/view.sh

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j2 --timeout 300
	FOVEA_BUILD_DIR=$(abspath $(BUILD_DIR)) $(BUILD_DIR)/venv/bin/python -m pytest -q tests/python

# Everything, under PREFIX (applied at install time: units and udev rules name
# PREFIX's paths) and staged under DESTDIR if given. docs/service.md.
install: build
	DESTDIR=$(DESTDIR) cmake --install $(BUILD_DIR) --prefix $(PREFIX)

# One .deb per component into $(BUILD_DIR)/packages (fovea, libfovea1,
# libfovea-dev, python3-fovea, fovea-view), checked by lintian in the tests.
package: build
	packaging/make_debs.sh $(BUILD_DIR) .

# libFuzzer targets (fuzz/, docs/fuzzing.md): clang + ASan + UBSan in their
# own build folder, each target run SECONDS seconds (what they find stays in
# build-fuzz/fuzz/crashes; the corpus grows in build-fuzz/fuzz/corpus).
FUZZ_DIR ?= build-fuzz
SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz: bootstrap
	cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DFOVEA_FUZZ=ON -DFOVEA_WERROR=OFF -DFOVEA_BUILD_TESTS=OFF \
	  -DFOVEA_BUILD_RENDERER=OFF
	cmake --build $(FUZZ_DIR) --target $(if $(FUZZ_TARGETS),fuzz_make_seeds $(addprefix fuzz_,$(FUZZ_TARGETS)),fovea_fuzzers)
	scripts/fuzz.sh $(FUZZ_DIR) $(SECONDS) $(FUZZ_TARGETS)

# The whole suite under ASan + UBSan, and the threaded tests under TSan, each
# in its own build folder (docs/fuzzing.md). Undefined behaviour and data
# races fail the run; tests/sanitizers/*.supp are where suppressions would
# go (third-party code only, each with its reason): they hold none.
# ASAN_TESTS=REGEX / TSAN_TESTS=REGEX pick a subset of ctest's tests
# (ASAN_TARGETS= the targets to build for it); PYTEST=0 skips the Python
# half of test-asan.
ASAN_DIR ?= build-asan
TSAN_DIR ?= build-tsan
ASAN_TESTS ?=
ASAN_TARGETS ?=
PYTEST ?= 1
# The tests whose code runs threads: every test that starts fovead or
# fovea-sim (device threads, the UDP publisher, the main loop), the device
# loop and the segment's reader/writer pairs.
TSAN_TESTS ?= $(shell grep -v '^#' tests/sanitizers/tsan_tests.txt)
TSAN_TARGETS ?= fovead fovea-sim fovea_cli fovea-decode fovea-probe $(shell grep -v '^#' tests/sanitizers/tsan_targets.txt)
# -O1 -g1 (line tables): stack traces keep file:line, and the sanitized
# compile costs half of -O2 -g (daemon.cpp with ASan+UBSan: 18.5 s vs 39.6 s CPU).
SAN_COMMON = -fno-omit-frame-pointer
# FOVEA_BUILD_BENCH=OFF: the benchmarks no test runs are not built (each main.cpp is
# ~150 s of sanitized compile).
SAN_BUILD = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFOVEA_WERROR=OFF -DFOVEA_BUILD_BENCH=OFF \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
# The sanitized trees share build/'s venv (tests run FOVEA_VENV_PYTHON from their own tree).
SAN_VENV = ln -sfn $(abspath $(BUILD_DIR))/venv
test-asan: bootstrap
	mkdir -p $(ASAN_DIR) && $(SAN_VENV) $(ASAN_DIR)/venv
	cmake -S . -B $(ASAN_DIR) -G Ninja $(SAN_BUILD) \
	  "-DCMAKE_C_FLAGS=-fsanitize=address,undefined -fno-sanitize-recover=undefined $(SAN_COMMON)" \
	  "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined -fno-sanitize-recover=undefined $(SAN_COMMON)" \
	  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined"
	cmake --build $(ASAN_DIR) $(if $(ASAN_TARGETS),--target $(ASAN_TARGETS))
	cd $(ASAN_DIR) && ASAN_OPTIONS=$(ASAN_OPTIONS_RUN):verify_asan_link_order=0 UBSAN_OPTIONS=$(UBSAN_OPTIONS_RUN) LSAN_OPTIONS=$(LSAN_OPTIONS_RUN) \
	  LD_PRELOAD=$(MESA_DRI) ctest --output-on-failure -j2 --timeout 600 $(if $(ASAN_TESTS),-R '$(ASAN_TESTS)')
	if [ "$(PYTEST)" = 1 ]; then FOVEA_BUILD_DIR=$(abspath $(ASAN_DIR)) ASAN_OPTIONS=$(ASAN_OPTIONS_RUN):detect_leaks=0 \
	  UBSAN_OPTIONS=$(UBSAN_OPTIONS_RUN) LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libubsan.so)" \
	  $(BUILD_DIR)/venv/bin/python -m pytest -q tests/python; fi
test-tsan: bootstrap
	mkdir -p $(TSAN_DIR) && $(SAN_VENV) $(TSAN_DIR)/venv
	cmake -S . -B $(TSAN_DIR) -G Ninja $(SAN_BUILD) \
	  "-DCMAKE_C_FLAGS=-fsanitize=thread $(SAN_COMMON)" "-DCMAKE_CXX_FLAGS=-fsanitize=thread $(SAN_COMMON)" \
	  "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread"
	cmake --build $(TSAN_DIR) --target $(TSAN_TARGETS)
	cd $(TSAN_DIR) && TSAN_OPTIONS=$(TSAN_OPTIONS_RUN) ctest --output-on-failure -j2 --timeout 600 -R '$(TSAN_TESTS)'
# Mesa dlcloses its driver at exit, before LeakSanitizer looks: what the
# driver's static data still points to is then reported as two 56-byte leaks
# with no stack (tests/sanitizers/lsan.supp). Preloaded, the driver stays mapped
# (ahead of libasan: verify_asan_link_order=0 allows that; it defines no malloc).
MESA_DRI ?= $(wildcard /usr/lib/$(shell gcc -print-multiarch)/dri/swrast_dri.so)
ASAN_OPTIONS_RUN = abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1
UBSAN_OPTIONS_RUN = print_stacktrace=1:halt_on_error=1:suppressions=$(abspath tests/sanitizers/ubsan.supp)
LSAN_OPTIONS_RUN = suppressions=$(abspath tests/sanitizers/lsan.supp)
TSAN_OPTIONS_RUN = halt_on_error=1:second_deadlock_stack=1:suppressions=$(abspath tests/sanitizers/tsan.supp)

# Every benchmark, JSON on stdout (minutes; numbers go to docs/): each
# fovea-bench-NAME (tests/bench/make_bench.sh checks none is missing) and the
# renderer's three.
bench: build
	$(BUILD_DIR)/bin/fovea bench latency --json
	$(BUILD_DIR)/bin/fovea bench throughput --json
	$(BUILD_DIR)/bin/fovea bench devices --json
	$(BUILD_DIR)/bin/fovea bench command --json
	$(BUILD_DIR)/bin/fovea bench clock --json
	$(BUILD_DIR)/bin/fovea bench filter --json
	$(BUILD_DIR)/bin/fovea bench vergence --json
	$(BUILD_DIR)/bin/fovea bench events --json --data ../shared/data/andersson2017
	$(BUILD_DIR)/bin/fovea bench predict --json --data ../shared/data/andersson2017
	$(BUILD_DIR)/bin/fovea bench stability --json
	$(BUILD_DIR)/bin/fovea bench sessions --json
	$(BUILD_DIR)/bin/fovea bench seat --json
	$(BUILD_DIR)/bin/fovea-view --headless --bench dof --json
	$(BUILD_DIR)/bin/fovea-view --headless --bench lod --json
	$(BUILD_DIR)/bin/fovea-view --headless --bench effects --json

clean:
	rm -rf $(BUILD_DIR)
