# A thin layer over CMake: `make run` and `make test` are the two commands of
# README.md. Variables: CP_REAL=double|float, BUILD_TYPE=Release|Asan|Debug,
# BUILD=<folder>, JOBS=<n>.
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

# The main job. (Until the scenario driver lands: the LBM benchmark on the
# paper's 40 x 40 x 10 box.)
run: build
	$(BUILD)/bench --kernel 'lbm-*' --size 40x40x10,256x128x128 --threads 1,2

test: build
	cd $(BUILD) && ctest --output-on-failure $(CTEST_ARGS)

bench: build
	$(BUILD)/bench

clean:
	rm -rf build
