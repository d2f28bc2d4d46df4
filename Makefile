# The two commands that matter: `make demo` and `make test`. Both install what is missing first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
DEPS := cmake g++ make pkg-config libopencv-dev libopencv-contrib-dev libeigen3-dev libcli11-dev \
        nlohmann-json3-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev libopenmpi-dev openmpi-bin clang libclang-rt-14-dev chromium ccache stress-ng
DEMO := out/demo
# The unit-test programs (ctest label "unit"): what `make sanitize` builds and runs under ASan+UBSan.
UNIT_TESTS := test_base test_cgpip test_json test_icimage test_pipeline test_hardware test_geometry test_yarp test_world test_stereo test_sim test_saliency

.PHONY: all deps build test stress-test stress-test-live demo bench sanitize fuzz format clean architecture

all: build

deps:
	@missing=$$(for p in $(DEPS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing $$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "make deps: all Debian packages present"; fi

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(JOBS)

test: deps build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# Every test while stress-ng loads the machine beyond its cores, STRESS_ROUNDS times in a row
# (STRESS_TESTS, a ctest -R regex, narrows it; LIVE_TESTS are those that wait on sockets,
# threads, clocks and processes).
STRESS_ROUNDS ?= 2
STRESS_WORKERS ?= 4
STRESS_TESTS ?=
LIVE_TESTS := ^(Yarp|Reconnecting|RealtimePacer|RemoteWorld|Pipeline|IcvRunYarp|IcvRunGazePort|IcvRunWorldPort|IcvRunErrors[.]Sigint|EvolveTool[.](Sigint|Killed)|GeneraliseTool[.]Killed|Mpi[.])
stress-test: deps build
	JOBS=$(JOBS) tests/stress/run_under_load.sh $(BUILD) $(STRESS_ROUNDS) $(STRESS_WORKERS) '$(STRESS_TESTS)'

stress-test-live: deps build
	JOBS=$(JOBS) tests/stress/run_under_load.sh $(BUILD) $(STRESS_ROUNDS) $(STRESS_WORKERS) '$(LIVE_TESTS)'

# Evolve a tea-box detector from two of the generated demo images, apply it to the others, then
# run it with icv-run over the images as a stream (detections, overlays, timing).
demo: deps build
	$(BUILD)/bin/icv-make-demo --out $(DEMO)/data --seed 1
	$(BUILD)/bin/cgpip-evolve --dataset $(DEMO)/data/manifest.json --time-budget 20 \
	  --seed 1 --out $(DEMO)/teabox.json --log $(DEMO)/run.jsonl --stats $(DEMO)/stats.json
	$(BUILD)/bin/cgpip-score $(DEMO)/teabox.json --dataset $(DEMO)/data/manifest.json --overlay $(DEMO)/overlays
	rm -rf $(DEMO)/run && mkdir -p $(DEMO)/run
	$(BUILD)/bin/icv-run --filter teabox=$(DEMO)/teabox.json --source dir:$(DEMO)/data/images \
	  --detections $(DEMO)/run/detections.jsonl --overlay $(DEMO)/run/overlays --stats $(DEMO)/run/stats.json

bench: deps build
	tests/perf/run_benchmarks.sh $(BUILD)

# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer.
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DICV_SANITIZE=ON -DICV_BUILD_BENCH=OFF \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
	cmake --build build-asan -j$(JOBS) --target $(UNIT_TESTS)
	cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j$(JOBS) -L unit

# libFuzzer on the YARP decoders for FUZZ_SECONDS, then on the JSON readers (every format the tools
# read) for FUZZ_JSON_SECONDS each, with clang in its own build dir; the corpora (seeded with the
# wire samples of ../shared and tests/fuzz/json_seeds) and any crash files stay in that build dir.
FUZZ_SECONDS ?= 30
FUZZ_JSON_SECONDS ?= 10
FUZZ_BUILD ?= build-fuzz
# Inputs up to 16 KiB: ~5x the executions a second of the 230 KB seed's length (which it truncates).
FUZZ_MAX_LEN ?= 16384
YARP_SAMPLES ?= ../shared/datasets/yarp-wire-sample
JSON_FORMATS := genome manifest checkpoint suite localiser scene toolchain against

fuzz:
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DICV_FUZZ=ON \
	  -DICV_BUILD_TESTS=OFF -DICV_BUILD_BENCH=OFF
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target fuzz_yarp fuzz_json
	@if [ ! -d "$(YARP_SAMPLES)" ]; then echo "make fuzz: $(YARP_SAMPLES) is absent (the seed corpus), not running"; \
	else mkdir -p $(FUZZ_BUILD)/corpus && cp $(YARP_SAMPLES)/*.bin $(FUZZ_BUILD)/corpus/ && \
	  $(FUZZ_BUILD)/bin/fuzz_yarp -max_total_time=$(FUZZ_SECONDS) -max_len=$(FUZZ_MAX_LEN) -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/ $(FUZZ_BUILD)/corpus; fi
	@set -e; for f in $(JSON_FORMATS); do \
	  mkdir -p $(FUZZ_BUILD)/json-corpus/$$f && cp tests/fuzz/json_seeds/$$f/*.json $(FUZZ_BUILD)/json-corpus/$$f/ && \
	  echo "make fuzz: JSON readers, $$f" && \
	  ICV_FUZZ_FORMAT=$$f $(FUZZ_BUILD)/bin/fuzz_json -max_total_time=$(FUZZ_JSON_SECONDS) -max_len=65536 \
	    -rss_limit_mb=1024 -timeout=10 -print_final_stats=1 -artifact_prefix=$(FUZZ_BUILD)/json-$$f- \
	    $(FUZZ_BUILD)/json-corpus/$$f </dev/null; done

format:
	find cgpip codegen runtime tools tests datasets -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) build-asan out

# docs/architecture.md's library graph, regenerated from CMake's graph (cmake/architecture.cmake).
architecture:
	cmake -DMODE=write -DSOURCE=$(CURDIR) -DWORK=$(abspath $(BUILD))/architecture -P cmake/architecture.cmake
