# Brixel: the two set-up commands are `make demo` and `make test`; both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: setup build demo test test-sanitize fuzz clean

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

# The whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer (docs/reliability.md); every
# report halts the test that made it. The validation layer's own process-lifetime caches are the only
# leaks suppressed (tests/sanitize/lsan.supp); the layer is preloaded so that it stays loaded when the
# loader lets it go, and its frames keep a module name to match.
SAN_BUILD ?= build-sanitize
VK_LAYER_LIB ?= $(firstword $(wildcard /usr/lib/*/libVkLayer_khronos_validation.so))
test-sanitize: setup
	cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBRIXEL_SANITIZE=ON
	cmake --build $(SAN_BUILD) -j $(JOBS)
	cd $(SAN_BUILD) && LD_PRELOAD=$(VK_LAYER_LIB) \
	  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:verify_asan_link_order=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --output-on-failure -j 2

# libFuzzer (docs/reliability.md): the targets of tests/fuzz built with clang, ASan and UBSan in
# build-fuzz/, each run FUZZ_SECONDS on a copy of its seed corpus; fails on any crash, leak, hang or
# sanitizer report and prints each target's executions. Not part of `make test`.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= fuzz_descs fuzz_sequence fuzz_mesh_load
# The sanitizers (clang's -fsanitize= list). For long runs that count executions, build elsewhere
# without ASan: make fuzz FUZZ_BUILD=build-fuzz-fast FUZZ_SANITIZERS=undefined,float-cast-overflow
FUZZ_SANITIZERS ?= address,undefined,float-cast-overflow
fuzz: setup
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBRIXEL_FUZZ=ON -DBRIXEL_BUILD_VULKAN=OFF \
	  -DBRIXEL_BUILD_TESTS=OFF -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DBRIXEL_FUZZ_SANITIZERS=$(FUZZ_SANITIZERS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(FUZZ_TARGETS)
	./tests/fuzz/run_fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD) $(SAN_BUILD) $(FUZZ_BUILD) build-fuzz-fast

# Every GPU test (ctest -L gpu) twice, in $(BUILD), each failing on any validation message as always
# (docs/reliability.md, "GPU-assisted validation"): first with synchronization validation, then with
# GPU-assisted validation and the Vulkan backend in descriptor-set mode (BRIXEL_VK_DESCRIPTORS=sets: the
# 1.3.239 layer's GPU-AV does not follow push descriptors). BRIXEL_SYNC_VALIDATION=0 keeps
# vulkan_backend_test from adding synchronization validation to the GPU-AV pass. Both passes run even
# when the first fails. Not part of `make test` or CI: about 15 minutes on 2 cores with lavapipe (4 for
# synchronization validation, 10.5 for GPU-AV; up to 18 for GPU-AV on a busy machine).
.PHONY: test-validation
test-validation: build
	@status=0; cd $(BUILD) && \
	echo "== synchronization validation" && \
	{ VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT \
	  ctest -L gpu --output-on-failure || status=1; } && \
	echo "== GPU-assisted validation, descriptor sets" && \
	{ VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_GPU_ASSISTED_EXT BRIXEL_VK_DESCRIPTORS=sets \
	  BRIXEL_SYNC_VALIDATION=0 ctest -L gpu --output-on-failure || status=1; } && \
	exit $$status

# Benchmarks (docs in tools/lab/bench/bench.h and tools/lab/sweep/sweep.h). On lavapipe both take long:
# blob-1m bakes for minutes at the default --repeat 5; pass e.g. BENCH_ARGS="--repeat 1" or SWEEP_ARGS="--quick".
.PHONY: sweep bench effects-sweep
BENCH_ARGS ?=
SWEEP_ARGS ?=
EFFECTS_SWEEP_ARGS ?=

sweep: build
	$(BUILD)/bin/brixel bench --sweep --out $(BUILD)/sweep $(SWEEP_ARGS)
	@echo "wrote $(BUILD)/sweep/sweep.csv, $(BUILD)/sweep/sweep.json and $(BUILD)/sweep/*.png"

# Speed against error of the effects (tools/lab/render/sweep_effects.py): brixel render over its settings on
# the bunny, the teapot and proc:room; about 5 minutes on 2 cores with lavapipe (EFFECTS_SWEEP_ARGS=--quick: 1).
# The first of python3, /usr/bin/python3 that has matplotlib (a pyenv python3 on PATH may not).
PLOT_PYTHON ?= $(shell for p in python3 /usr/bin/python3; do $$p -c 'import matplotlib' 2>/dev/null && echo $$p && break; done)
effects-sweep: build
	$(PLOT_PYTHON) tools/lab/render/sweep_effects.py $(BUILD)/bin/brixel $(BUILD)/effects-sweep $(EFFECTS_SWEEP_ARGS)

bench: build
	$(BUILD)/bin/brixel bench data/meshes/bunny.obj --json $(BUILD)/bench_bunny.json $(BENCH_ARGS)
	$(BUILD)/bin/brixel bench proc:blob-1m --json $(BUILD)/bench_blob1m.json $(BENCH_ARGS)
	@echo "wrote $(BUILD)/bench_bunny.json and $(BUILD)/bench_blob1m.json"
