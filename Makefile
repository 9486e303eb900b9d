# The two README commands: `make demo` and `make test`. Both install their dependencies first.
SHELL := /bin/bash
export PATH := /usr/bin:/bin:/usr/sbin:/sbin:$(PATH)

.PHONY: deps build test demo bench-slam bench-graph bench-maps bench-lifelong bench-nodes clean
deps:
	scripts/install_deps.sh
build: deps
	scripts/build.sh
test: build
	scripts/run_tests.sh
demo: build
	scripts/demo.sh
bench-slam: build
	scripts/bench_slam.sh
bench-graph: build
	scripts/bench_graph.sh
bench-maps: build
	scripts/bench_maps.sh
bench-lifelong: build
	scripts/bench_lifelong.sh
bench-nodes: build
	scripts/bench_nodes.sh
clean:
	rm -rf ws out
