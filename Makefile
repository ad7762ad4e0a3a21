# Thin wrapper: the quick start is `make demo` and `make test`.
MAKEFLAGS += --no-print-directory
BUILD ?= build
JOBS ?= 2
CMAKE_ARGS ?=
DEM ?= $(BUILD)/apps/dem
OUT ?= out

.PHONY: all deps configure build build-dem demo test bench clean

all: build

deps:
	@scripts/deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The demo needs only the program, not the test binary.
build-dem: configure
	@cmake --build $(BUILD) -j $(JOBS) --target dem

demo: build-dem
	@scripts/demo.sh $(DEM) $(OUT)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	@$(DEM) bench pack --n 20000 --json

clean:
	rm -rf $(BUILD) $(OUT)
