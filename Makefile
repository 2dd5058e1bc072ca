# talkhead: two commands to start, `make demo` and `make test`.
BUILD ?= build
JOBS  ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test demo bench sanitize-build test-sanitize fuzz clean

all: build

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --output-junit ctest-junit.xml
	scripts/check-skips $(BUILD)/ctest-junit.xml

demo: build
	$(BUILD)/bin/talkhead demo

bench: build
	@for b in $(BUILD)/bin/bench_*; do echo "== $$b"; $$b --benchmark_repetitions=5 --benchmark_report_aggregates_only=true || exit 1; done

# One instrumented build (clang, AddressSanitizer + UBSan, libFuzzer coverage) serves both
# the sanitized test suite and the fuzzers, so CI compiles the project twice, not three times.
SANITIZE_BUILD ?= build-sanitize
FUZZ_SECONDS ?= 60
SANITIZE_ENV = LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=0

$(SANITIZE_BUILD)/CMakeCache.txt:
	CC=clang CXX=clang++ cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DTALKHEAD_SANITIZE=ON -DTALKHEAD_FUZZ=ON -DTALKHEAD_BENCH=OFF

sanitize-build: deps $(SANITIZE_BUILD)/CMakeCache.txt
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)

# The tests labelled slow (training the demo, the whole shared corpus) run in `make test` only:
# under the sanitizers they would take most of CI's time and cover no code the others miss.
test-sanitize: sanitize-build
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS) -LE slow --output-junit ctest-junit.xml
	scripts/check-skips $(SANITIZE_BUILD)/ctest-junit.xml

# Each libFuzzer harness for FUZZ_SECONDS on a seed corpus from the embedded data.
fuzz: sanitize-build
	$(SANITIZE_ENV) scripts/run-fuzzers $(SANITIZE_BUILD) $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) build-fuzz
