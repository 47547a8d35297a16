# Thin wrapper over CMake (neovim-style). Every target bootstraps first.
BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
DURATION ?= 0
CMAKE_FLAGS ?=

PREFIX ?= /usr/local
DESTDIR ?=

.PHONY: all bootstrap build demo view test bench clean install package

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

# Every benchmark, JSON on stdout (minutes; numbers go to docs/).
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
	$(BUILD_DIR)/bin/fovea-view --headless --bench dof --json
	$(BUILD_DIR)/bin/fovea-view --headless --bench lod --json
	$(BUILD_DIR)/bin/fovea-view --headless --bench effects --json

clean:
	rm -rf $(BUILD_DIR)
