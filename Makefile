# Two entry points: `make run` (set up, build, fly the default course) and `make test`.
BUILD ?= build
JOBS ?= $(shell nproc)

SAN_BUILD ?= build-sanitize
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60

PREFIX ?= /usr/local
# ON: compiled for this machine's processor (-march=native, QUADNAV_NATIVE); NATIVE=OFF for a
# portable build, e.g. a package or a container built on another machine.
NATIVE ?= ON

.PHONY: run test test-sanitize test-slurm fuzz setup setup-browser setup-fuzz setup-slurm build bench install clean

run: build
	./$(BUILD)/quadnav fly courses/default.json --perturb 0.2 --seed 1 --out $(BUILD)/run

test: setup-browser build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The unit tests and the program's exit-code tests under AddressSanitizer + UBSan (every finding
# fatal, leaks included).
test-sanitize: setup
	cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUADNAV_SANITIZE=address,undefined
	cmake --build $(SAN_BUILD) -j$(JOBS)
	cd $(SAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j$(JOBS) -E '^(report_|cli_mutated_courses|clang_format|python_module|install_and_consume)'

# libFuzzer on the course reader and the planner, FUZZ_SECONDS each (clang, ASan + UBSan).
fuzz: setup-fuzz
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DQUADNAV_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j$(JOBS)
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

setup:
	@scripts/setup.sh

setup-browser:
	@scripts/setup.sh --browser

setup-fuzz:
	@scripts/setup.sh --fuzz

setup-slurm:
	@scripts/setup.sh --slurm

# A one-node Slurm cluster on localhost runs a verify job array of 4 shards; the merged result
# must equal the same batch run directly (scripts/slurm_test.sh; stops the daemons it started).
test-slurm: setup-slurm build
	scripts/slurm_test.sh $(BUILD)/quadnav

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DQUADNAV_NATIVE=$(NATIVE)
	cmake --build $(BUILD) -j$(JOBS)

bench: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DQUADNAV_BUILD_BENCH=ON \
	  -DQUADNAV_NATIVE=$(NATIVE)
	cmake --build $(BUILD) -j$(JOBS)
	scripts/benchmarks.sh $(BUILD)

# Headers, libraries, the program, report assets, CMake package and pkg-config files into PREFIX.
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD)
