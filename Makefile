# The two set-up commands of the README: `make run` (main job) and `make test` (all tests);
# `make findings` reruns the sweeps behind the README's verdicts and writes docs/findings/.
BUILD ?= build
JOBS ?= $(shell nproc)
FINDINGS_ARGS ?=

.PHONY: deps run-deps build run deb test bench clean findings
deps:
	bash scripts/install-deps.sh

run-deps:
	bash scripts/install-deps.sh run

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSTAIRLAB_TESTS=ON
	cmake --build $(BUILD) -j $(JOBS)

# The main job builds only the stairlab binary (the tests are built by `make test`).
run: run-deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSTAIRLAB_TESTS=OFF
	cmake --build $(BUILD) -j $(JOBS) --target stairlab
	mkdir -p results
	$(BUILD)/stairlab run experiments/paper-airbus-staircase.yaml --out results/paper-airbus-staircase.json \
	  --trace results/paper-airbus-staircase-trace.csv
	$(BUILD)/stairlab plot results/paper-airbus-staircase-trace.csv --out results
	$(BUILD)/stairlab filmstrip results/paper-airbus-staircase-trace.csv --out results/paper-airbus-staircase-filmstrip.png
	$(BUILD)/stairlab replay results/paper-airbus-staircase-trace.csv --out results/paper-airbus-staircase-replay.html

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# Every verdict of the README from one command (scripts/findings.py; FINDINGS_ARGS="--only noise",
# "--smoke", "--write-only", "--fresh"). Builds only the stairlab binary.
findings: run-deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSTAIRLAB_TESTS=OFF
	cmake --build $(BUILD) -j $(JOBS) --target stairlab
	/usr/bin/python3 scripts/findings.py --jobs $(JOBS) --stairlab $(BUILD)/stairlab $(FINDINGS_ARGS)

# A Debian package of the binary and its data (CPack): build/stairlab_VERSION_ARCH.deb.
deb:
	bash scripts/install-deps.sh deb
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DSTAIRLAB_TESTS=OFF
	cmake --build $(BUILD) -j $(JOBS) --target stairlab
	cd $(BUILD) && cpack -G DEB

bench: build
	$(BUILD)/stairlab bench

clean:
	rm -rf $(BUILD)
