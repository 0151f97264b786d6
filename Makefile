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
	$(BUILD)/stairlab stand --scene assets/scenes/flat.yaml --duration 10 --out results/stand-flat.json

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/stairlab bench

clean:
	rm -rf $(BUILD)
