# The two set-up commands of the README: `make run` (main job) and `make test` (all tests).
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: deps build run test bench clean
deps:
	bash scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

run: build
	mkdir -p results
	$(BUILD)/stairlab run experiments/paper-airbus-staircase.yaml --out results/paper-airbus-staircase.json \
	  --trace results/paper-airbus-staircase-trace.csv
	$(BUILD)/stairlab plot results/paper-airbus-staircase-trace.csv --out results
	$(BUILD)/stairlab filmstrip results/paper-airbus-staircase-trace.csv --out results/paper-airbus-staircase-filmstrip.png
	$(BUILD)/stairlab replay results/paper-airbus-staircase-trace.csv --out results/paper-airbus-staircase-replay.html

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/stairlab bench

clean:
	rm -rf $(BUILD)
