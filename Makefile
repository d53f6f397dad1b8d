# Two entry points: `make run` (set up, build, fly the default course) and `make test`.
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: run test setup setup-browser build bench clean

run: build
	./$(BUILD)/quadnav fly courses/default.json --perturb 0.2 --seed 1 --out $(BUILD)/run

test: setup-browser build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

setup:
	@scripts/setup.sh

setup-browser:
	@scripts/setup.sh --browser

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j$(JOBS)

bench: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DQUADNAV_BUILD_BENCH=ON
	cmake --build $(BUILD) -j$(JOBS)
	./$(BUILD)/bench/bench_planner
	./$(BUILD)/bench/bench_ocp
	bench/bench_closed_loop.sh $(BUILD)/quadnav

clean:
	rm -rf $(BUILD)
