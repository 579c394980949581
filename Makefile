# The two set-up commands are `make demo` and `make test` (README.md).
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
BUILD ?= build
ASAN_BUILD ?= build-asan
DECODER_BUILD ?= build-decoder
PREFIX ?= /usr/local
# ccache (installed by the deps script) makes rebuilds after a branch switch or a fresh
# build directory cheap; the build does not need it.
LAUNCHER := $(if $(shell command -v ccache 2>/dev/null),-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

.PHONY: deps deps-extra build tools asan test test-release test-asan demo bench bench-memory bench-acl fuzz fuzz-smoke conformance clean decoder install soak wasm player

deps:
	@bash scripts/install-deps.sh

deps-extra:
	@bash scripts/install-deps.sh --extra

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo $(LAUNCHER)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The libraries and the five programs only (no tests, no benchmarks).
tools: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS) --target tools

$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DBONESTREAM_SANITIZE=ON -DBONESTREAM_BENCH=OFF $(LAUNCHER)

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

# Peak RSS of bap_encode / bba_decode on a 10-minute 120 fps clip (made at run time).
bench-memory: tools
	@bash bench/stream_memory.sh $(BUILD)/bin

# bonestream beside ACL (bench/acl_compare/README.md): `make bench-acl ACL_DIR=/path/to/acl
# [RTM_DIR=/path/to/rtm]`, ACL checked out outside this tree. Figures: bench/RESULTS.md.
bench-acl:
	@ACL_DIR="$(ACL_DIR)" RTM_DIR="$(RTM_DIR)" bash bench/acl_compare.sh $(BUILD)
# The full live soak (transport/tests/live_soak.cpp; `make test` runs a 10 s version): 60 s of
# the CMU clip through a mosquitto the program starts on loopback, 50 receivers joining at random
# times, half of them behind a 5 % lossy relay; once per --latency mode; then the same through an
# nginx it starts (live DASH, half the receivers losing 5 % of the segments). Figures: bench/RESULTS.md.
soak: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS) --target live_soak
	$(BUILD)/bin/live_soak --seconds 60 --receivers 50 --latency low --json $(BUILD)/soak_low.json
	$(BUILD)/bin/live_soak --seconds 60 --receivers 50 --latency normal --json $(BUILD)/soak_normal.json
	$(BUILD)/bin/live_soak --transport dash --seconds 60 --receivers 50 --json $(BUILD)/soak_dash.json

fuzz: deps-extra
	@bash scripts/fuzz.sh

fuzz-smoke: deps-extra
	@FUZZ_SECONDS=10 bash scripts/fuzz.sh

# The embeddable decoder alone (needs only a C/C++ compiler): bonestream_decoder and
# bonestream_codec, the C API, the installed-package example test.
$(DECODER_BUILD)/CMakeCache.txt:
	cmake -S . -B $(DECODER_BUILD) -DCMAKE_BUILD_TYPE=Release -DBONESTREAM_DECODER_ONLY=ON $(LAUNCHER)

decoder: $(DECODER_BUILD)/CMakeCache.txt
	cmake --build $(DECODER_BUILD) -j $(JOBS)

# Headers, libraries, CMake package and pkg-config file into $(PREFIX) (make install
# PREFIX=$$HOME/.local; DESTDIR is honoured). Built decoder-only, so no other dependency.
install: decoder
	cmake --install $(DECODER_BUILD) --prefix $(PREFIX)

# The decoder in WebAssembly (emscripten): build-wasm/dist/bonestream.mjs + bonestream_core.wasm.
wasm: deps
	@bash wasm/build.sh build-wasm

# The browser player (player/): bundles the page with the WASM decoder into build-player/ and
# serves it on 127.0.0.1 (PORT=8080); prints the URL.
player: wasm tools
	@bash player/serve.sh build-wasm/dist build-player $(BUILD)/bin

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(DECODER_BUILD) build-fuzz build-wasm build-player
