# The two commands for a fresh machine:
#   make demo   sets everything up and runs the main job on a built-in default
#   make test   sets everything up and runs every test
.PHONY: setup demo test

setup:
	bash scripts/setup.sh

demo: setup
	.venv/bin/pedtrack demo --out out/demo

test: setup
	PEDTRACK_DATA=$${PEDTRACK_DATA:-$(abspath ../shared/data)} bash scripts/test.sh
