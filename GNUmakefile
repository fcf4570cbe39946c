# A thin layer over CMake: `make run` and `make test` are the two commands of
# README.md. Variables: CP_REAL=double|float, BUILD_TYPE=Release|Asan|Debug,
# BUILD=<folder>, JOBS=<n>; for run: SCENARIO=<ini>, OUT=<prefix>,
# RUN_ARGS="--set run.duration=10min ...".
CP_REAL    ?= double
BUILD_TYPE ?= Release
BUILD      ?= build/$(CP_REAL)$(if $(filter-out Release,$(BUILD_TYPE)),-$(BUILD_TYPE))
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CTEST_ARGS ?= -LE long
# tests run one at a time: each uses every core through OpenMP, and two at
# once would oversubscribe the cores (spinning barriers then stall).

.PHONY: all deps build run test bench clean
all: build

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCP_REAL=$(CP_REAL) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) >/dev/null
	@cmake --build $(BUILD) -j$(JOBS)

# The main job: the default scenario (the paper's Fig. 1 scene, 2 h of
# physical time, a few minutes on 2 cores); writes out/default.h5 (+ .xmf,
# checkpoint) and its figures out/default_*.png.
SCENARIO ?= driver/scenarios/default.ini
OUT      ?= out/default
RUN_ARGS ?=
run: build
	@mkdir -p $(dir $(OUT))
	$(BUILD)/chemopost run $(SCENARIO) --output $(OUT) $(RUN_ARGS)

test: build
	cd $(BUILD) && ctest --output-on-failure $(CTEST_ARGS)

bench: build
	$(BUILD)/bench

clean:
	rm -rf build
