# Brixel: the two set-up commands are `make demo` and `make test`; both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: setup build demo test clean

setup:
	./scripts/setup.sh

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/bin/brixel conform data/meshes/bunny.obj --json $(BUILD)/bunny.json --image $(BUILD)/bunny.png
	@echo "wrote $(BUILD)/bunny.json and $(BUILD)/bunny.png"

test: build
	cd $(BUILD) && ctest --output-on-failure -j 2

clean:
	rm -rf $(BUILD)

# Benchmarks (docs in tools/lab/bench/bench.h and tools/lab/sweep/sweep.h). On lavapipe both take long:
# blob-1m bakes for minutes at the default --repeat 5; pass e.g. BENCH_ARGS="--repeat 1" or SWEEP_ARGS="--quick".
.PHONY: sweep bench
BENCH_ARGS ?=
SWEEP_ARGS ?=

sweep: build
	$(BUILD)/bin/brixel bench --sweep --out $(BUILD)/sweep $(SWEEP_ARGS)
	@echo "wrote $(BUILD)/sweep/sweep.csv, $(BUILD)/sweep/sweep.json and $(BUILD)/sweep/*.png"

bench: build
	$(BUILD)/bin/brixel bench data/meshes/bunny.obj --json $(BUILD)/bench_bunny.json $(BENCH_ARGS)
	$(BUILD)/bin/brixel bench proc:blob-1m --json $(BUILD)/bench_blob1m.json $(BENCH_ARGS)
	@echo "wrote $(BUILD)/bench_bunny.json and $(BUILD)/bench_blob1m.json"
