# The two set-up commands are `make demo` and `make test` (README.md).
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
BUILD ?= build
ASAN_BUILD ?= build-asan

.PHONY: deps deps-extra build tools asan test test-release test-asan demo bench fuzz fuzz-smoke conformance clean

deps:
	@bash scripts/install-deps.sh

deps-extra:
	@bash scripts/install-deps.sh --extra

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The libraries and the five programs only (no tests, no benchmarks).
tools: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS) --target tools

$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DBONESTREAM_SANITIZE=ON -DBONESTREAM_BENCH=OFF

asan: deps $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS)

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-asan: asan
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -E '_slow$$'

# Every test in the release build, then again under ASan+UBSan.
test: test-release test-asan

demo: tools
	@bash scripts/demo.sh $(BUILD)/bin

bench: build deps-extra
	@bash bench/run.sh $(BUILD)/bin

fuzz: deps-extra
	@bash scripts/fuzz.sh

fuzz-smoke: deps-extra
	@FUZZ_SECONDS=10 bash scripts/fuzz.sh

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) build-fuzz
