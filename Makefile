# Animal Gaits: one entry point for setup, build, tests and benchmarks.
#   make test   - creates .venv if absent, installs the verification package, builds the
#                 workspace, runs fmt check, clippy -D warnings, cargo test and pytest.
#   make bench  - criterion benchmarks (and the Python comparison benches).
#   make demo   - arrives with the FMU/co-simulation issue.

VENV    := .venv
PY      := $(VENV)/bin/python
CARGO   ?= cargo
PYTEST_ARGS ?= -q -rA

.PHONY: all setup build lint test cargo-test pytest bench demo clean regen-robots check-robots

all: build

$(VENV)/.installed: verification/pyproject.toml verification/requirements-lock.txt
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r verification/requirements-lock.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e verification
	@touch $@

setup: $(VENV)/.installed

build:
	$(CARGO) build --release --workspace --all-targets

lint:
	$(CARGO) fmt --all --check
	$(CARGO) clippy --release --workspace --all-targets -- -D warnings

cargo-test: build
	$(CARGO) test --release --workspace

pytest: setup build
	$(PY) -m pytest verification/tests $(PYTEST_ARGS)

check-robots:
	python3 tools/gen_robots.py --check

test: setup build lint check-robots cargo-test pytest

bench: setup build
	$(CARGO) bench -p animal_gaits --bench dynamics
	$(PY) -m animal_gaits_verify.bench_dynamics

regen-robots:
	python3 tools/gen_robots.py

demo:
	@echo "make demo: the default co-simulation arrives with the FMU issue (#3) and the report with #6; not available yet." >&2
	@exit 2

clean:
	$(CARGO) clean
	rm -rf $(VENV)
