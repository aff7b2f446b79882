# fruitcool — thin wrapper over CMake/ctest.
#
#   make run     install missing Debian packages, build, run the default study
#   make test    the same set-up, then the whole quick test suite (and the
#                unit tests again under AddressSanitizer + UBSan)
#   make bench   build and run the benchmarks in bench/
#
# Variables: BUILD (build folder), JOBS (parallel jobs), CMAKE_ARGS.

BUILD      ?= build
BUILD_SAN  ?= build-san
JOBS       ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_ARGS ?=
RUN_CASE   ?= examples/quick.ini
RUN_OUT    ?= runs/quick

.PHONY: all deps build build-san run test test-quick test-san bench clean distclean

all: build

deps:
	@sh scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DFC_WERROR=ON $(CMAKE_ARGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

$(BUILD_SAN)/CMakeCache.txt:
	cmake -S . -B $(BUILD_SAN) -DCMAKE_BUILD_TYPE=Debug -DFC_WERROR=ON -DFC_SANITIZE=ON $(CMAKE_ARGS)

build-san: deps $(BUILD_SAN)/CMakeCache.txt
	cmake --build $(BUILD_SAN) -j $(JOBS)

run: build
	@sh scripts/run-default.sh $(BUILD)/fruitcool $(RUN_CASE) $(RUN_OUT)

test-quick: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE "slow|bench"

test-san: build-san
	cd $(BUILD_SAN) && ctest --output-on-failure -j $(JOBS) -L unit

test: test-quick test-san

bench: build
	sh bench/run-all.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(BUILD_SAN)

distclean: clean
	rm -rf runs
