# Animal Gaits: one entry point for setup, build, tests and benchmarks.
#   make test   - installs the Debian packages it needs (test-deps, render-deps, fmu-deps), creates
#                 .venv if absent, installs the verification package, builds the workspace, runs fmt
#                 check, clippy -D warnings, the import-cycle check, cargo test (and the FMU import
#                 test after make fmu), pytest of verification/tests and tests, and valgrind.
#   make bench  - criterion benchmarks (and the Python comparison benches).
#   make demo   - sets up, builds the FMU, runs the Aliengo ramp in MuJoCo, writes out/demo/report.html.
#   make robustness  - the robustness scorecard sweep (verification/sweeps/robustness.toml) into
#                      target/sweeps/robustness, then the README's scorecard table.
#   make bench-sweep - gaits-sweep's cost: cells per minute with 1 and 2 workers, overhead per cell.
#   make folds  - the motion folds check: each of 4 folds of the mocap clips alone as the planner's
#                 database, every robot on both plants through the ramp and the turn (gaits-folds).

VENV    := .venv
PY      := $(VENV)/bin/python
CARGO   ?= cargo
PYTEST_ARGS ?= -q -rA

.PHONY: all setup build lint test cargo-test fmu-import-test pytest bench demo clean regen-robots check-robots \
        check-motion-data check-import-cycles render-deps test-deps

# apt-get install the Debian packages of $(1) that are missing (as root, or through sudo); $(2) names
# the target in the messages. Every *-deps target uses this one recipe.
define apt_install
	@if ! command -v dpkg >/dev/null 2>&1; then \
	  echo "make $(2): not a Debian system; install the equivalents of: $(1)" >&2; exit 0; fi; \
	missing=""; for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  sudo=""; [ "$$(id -u)" = 0 ] || sudo=sudo; \
	  echo "make $(2): installing$$missing"; \
	  $$sudo env DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  $$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi
endef

# What the tests need beyond the render and FMU packages: libclang for bindgen (the fmi crate of the
# FMU import test), valgrind (valgrind-fmu, fuzz), binutils (objcopy, objdump of the packed FMU).
TEST_DEBIAN_PACKAGES := libclang-dev valgrind binutils

test-deps:
	$(call apt_install,$(TEST_DEBIAN_PACKAGES),test-deps)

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

# The workspace's default members: what builds and passes on a fresh clone. The FMU import test
# (tests/fmu_import) needs the packed FMU and libclang, so it runs on its own after make fmu.
cargo-test: build
	$(CARGO) test --release

fmu-import-test: test-deps fmu
	$(CARGO) test --release -p fmu_import

pytest: setup build
	$(PY) -m pytest verification/tests tests $(PYTEST_ARGS)

check-import-cycles:
	python3 tools/check_import_cycles.py

check-robots:
	python3 tools/gen_robots.py --check

check-motion-data:
	python3 tools/gen_motion_data.py --check

test: test-deps render-deps setup build lint check-robots check-motion-data check-import-cycles check-fmu-portability \
      cargo-test fmu-import-test pytest valgrind-fmu

# Criterion benches, then the Python benches that time Pinocchio and the QP solvers on the same
# problems in the same run. The QP bench (Rust's solvers through `gaits qp-bench`, then DAQP, HPIPM,
# ProxQP, PIQP, Clarabel and OSQP, QP by QP) reads two dumps: the fixed trot's, which the walking
# test writes (run first if missing), and the default gait's (motion matching on the FMU's packed
# data/, no MANN clips needed), written by a short ramp run (3 s here) if missing.
QP_TROT_DUMPS := target/verification/qp_walk_dumps/aliengo
QP_MM_DUMPS   := target/verification/qp_mm_dumps/aliengo
QP_BENCH_ARGS ?= --every 2
bench: setup build fmu
	$(CARGO) bench -p animal_gaits --bench dynamics
	$(PY) -m animal_gaits_verify.bench_dynamics
	$(CARGO) bench -p animal_gaits --bench locomotion
	$(CARGO) bench -p animal_gaits --bench active_set
	$(CARGO) bench -p animal_gaits --bench planner
	test -d $(QP_TROT_DUMPS) || $(PY) -m pytest tests/test_walk_mujoco.py -q
	$(PY) -m animal_gaits_verify.bench_qp $(QP_TROT_DUMPS) $(QP_BENCH_ARGS) --out target/verification/bench_qp_trot.json
	test -d $(QP_MM_DUMPS) || $(PY) -m animal_gaits_verify.cosim --robot aliengo --command ramp:0.9 --duration 8 \
	    --qp-dump-dir $(QP_MM_DUMPS) --out target/verification/qp_mm_run --no-plots --quiet
	$(PY) -m animal_gaits_verify.bench_qp $(QP_MM_DUMPS) $(QP_BENCH_ARGS) --out target/verification/bench_qp_mm.json
	$(PY) -m animal_gaits_verify.bench_cosim

regen-robots:
	python3 tools/gen_robots.py

# The demo: from a fresh clone, set up the venv, build the FMU, run the Fig. 6 ramp (0 -> 0.9 m/s over
# 30 s) for Aliengo in MuJoCo and write out/demo/report.html with the plots (~1 min after the build)
# and its video (video.py: 960 frames, 45-100 s on this 2-core machine with EGL/llvmpipe).
DEMO_OUT := out/demo
demo: render-deps setup fmu
	$(PY) -m animal_gaits_verify.compare --robot aliengo --scenario ramp --plants mujoco --out $(DEMO_OUT)
	@echo "make demo: the report is $(abspath $(DEMO_OUT))/report.html"

clean:
	$(CARGO) clean
	rm -rf $(VENV)

# ---- FMU ---------------------------------------------------------------------------------------
#   make fmu          - target/fmu/AnimalGaits.fmu: modelDescription.xml (generated from
#                       fmu/src/variables.rs), binaries/linux64/AnimalGaits.so (the cdylib, linked
#                       by zig against glibc $(FMU_GLIBC), debug info stripped) and
#                       resources/robots/*.{urdf,toml}; the unpacked tree is kept in target/fmu/AnimalGaits.
#   make valgrind-fmu - 100 instantiate/step/free cycles of that binary under valgrind (C harness,
#                       tools/fmu_leak_harness); fails on definite leaks or memory errors.
#   make check-fmu-portability - fails if the packed binary needs a glibc symbol version above
#                       $(FMU_GLIBC) or carries .debug_* sections (tools/check_fmu_portability.py).
FMU_DIR      := target/fmu
FMU_STAGE    := $(FMU_DIR)/AnimalGaits
FMU          := $(FMU_DIR)/AnimalGaits.fmu
LEAK_HARNESS := $(FMU_DIR)/fmu_leak_harness

# Linked against this machine's glibc the binary would load only on systems at least as new; zig
# links it against glibc $(FMU_GLIBC)'s symbol versions instead, so it loads on every x86-64 Linux
# from RHEL 7 / Ubuntu 14.04 on. zig is the ziglang wheel in the venv (make setup); cargo-zigbuild is
# built from crates.io into target/tools on first use. The zig build has its own target directory,
# target/$(FMU_RUST_TARGET)/release, and keeps its debug info there: only the packed copy is stripped.
FMU_GLIBC              := 2.17
FMU_RUST_TARGET        := x86_64-unknown-linux-gnu
FMU_LINUX64_LIB        := target/$(FMU_RUST_TARGET)/release/libanimal_gaits_fmu.so
CARGO_ZIGBUILD_VERSION := 0.25.0
CARGO_ZIGBUILD_ROOT    := target/tools/cargo-zigbuild-$(CARGO_ZIGBUILD_VERSION)
CARGO_ZIGBUILD         := $(CARGO_ZIGBUILD_ROOT)/bin/cargo-zigbuild
# objcopy strips the packed binary, objdump checks it.
FMU_DEBIAN_PACKAGES    := binutils

.PHONY: fmu valgrind-fmu check-fmu-portability fmu-deps

$(CARGO_ZIGBUILD):
	$(CARGO) install --locked --quiet cargo-zigbuild@$(CARGO_ZIGBUILD_VERSION) --root $(CARGO_ZIGBUILD_ROOT)

fmu-deps:
	$(call apt_install,$(FMU_DEBIAN_PACKAGES),fmu-deps)

fmu: setup fmu-deps $(CARGO_ZIGBUILD)
	$(CARGO) build --release -p animal_gaits_fmu --lib --bin gen_model_description
	CARGO_ZIGBUILD_PYTHON_PATH=$(abspath $(PY)) $(CARGO_ZIGBUILD) zigbuild --release -p animal_gaits_fmu --lib --target $(FMU_RUST_TARGET).$(FMU_GLIBC)
	rm -rf $(FMU_STAGE) $(FMU)
	mkdir -p $(FMU_STAGE)/binaries/linux64 $(FMU_STAGE)/resources/robots $(FMU_STAGE)/resources/motion
	target/release/gen_model_description $(FMU_STAGE)/modelDescription.xml
	@cmp -s $(FMU_STAGE)/modelDescription.xml modelDescription.xml || echo "make fmu: warning: ./modelDescription.xml differs from the generated one (the cargo test fails until it is regenerated): target/release/gen_model_description modelDescription.xml" >&2
	objcopy --strip-debug $(FMU_LINUX64_LIB) $(FMU_STAGE)/binaries/linux64/AnimalGaits.so
	cp robots/*.urdf robots/*.toml $(FMU_STAGE)/resources/robots/
	$(CARGO) build --release -p animal_gaits --bin gaits
	target/release/gaits database --mocap data --out $(FMU_STAGE)/resources/motion/default.agdb
	cd $(FMU_STAGE) && if command -v zip >/dev/null 2>&1; then zip -q -X -r ../AnimalGaits.fmu modelDescription.xml binaries resources; else python3 -m zipfile -c ../AnimalGaits.fmu modelDescription.xml binaries resources; fi
	@echo "make fmu: built $(FMU)"

valgrind-fmu: fmu
	$(CC) -std=c11 -O1 -g -Wall -Wextra -Werror -o $(LEAK_HARNESS) tools/fmu_leak_harness/fmu_leak_harness.c -ldl -lm
	valgrind --leak-check=full --show-leak-kinds=definite,indirect,possible --errors-for-leak-kinds=definite --error-exitcode=1 $(LEAK_HARNESS) $(FMU_STAGE) 100

check-fmu-portability: fmu
	python3 tools/check_fmu_portability.py $(FMU) --max-glibc $(FMU_GLIBC)

# The FMU tests of pytest need the packed FMU.
pytest: fmu

# ---- randomized call sequences against the FMU binary ---------------------------------------------
#   make fuzz-harness - target/fmu_fuzz/fmu_fuzz (tools/fmu_fuzz/fmu_fuzz.c) and the same program built
#                       with AddressSanitizer and UBSan; tests/test_fmu_fuzz.py runs them
#                       (in make test: 10,000 sequences, and 300 under the sanitizers).
#   make fuzz         - FUZZ_SEQUENCES sequences from seed FUZZ_FIRST_SEED through the same test, then
#                       FUZZ_VALGRIND_SEQUENCES of them in one process under valgrind (memory errors).
#                       One seed again, with its call trace: target/fmu_fuzz/fmu_fuzz target/fmu/AnimalGaits SEED 1 --trace
FUZZ_DIR                := target/fmu_fuzz
FUZZ_HARNESS            := $(FUZZ_DIR)/fmu_fuzz
FUZZ_HARNESS_SANITIZED  := $(FUZZ_DIR)/fmu_fuzz_sanitized
FUZZ_CFLAGS             := -std=c11 -g -Wall -Wextra -Werror
FUZZ_SEQUENCES          ?= 200000
FUZZ_FIRST_SEED         ?= 1
FUZZ_VALGRIND_SEQUENCES ?= 100

.PHONY: fuzz-harness fuzz

fuzz-harness: $(FUZZ_HARNESS) $(FUZZ_HARNESS_SANITIZED)

$(FUZZ_HARNESS): tools/fmu_fuzz/fmu_fuzz.c tools/fmu_harness_common/fmu_harness_common.h
	@mkdir -p $(@D)
	$(CC) $(FUZZ_CFLAGS) -O2 -o $@ $< -ldl -lm

$(FUZZ_HARNESS_SANITIZED): tools/fmu_fuzz/fmu_fuzz.c tools/fmu_harness_common/fmu_harness_common.h
	@mkdir -p $(@D)
	$(CC) $(FUZZ_CFLAGS) -O1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined -o $@ $< -ldl -lm

fuzz: setup fmu fuzz-harness
	FUZZ_SEQUENCES=$(FUZZ_SEQUENCES) FUZZ_FIRST_SEED=$(FUZZ_FIRST_SEED) $(PY) -m pytest tests/test_fmu_fuzz.py $(PYTEST_ARGS)
	cd $(FUZZ_DIR) && valgrind --error-exitcode=1 --leak-check=no ./fmu_fuzz $(abspath $(FMU_STAGE)) $(FUZZ_FIRST_SEED) $(FUZZ_VALGRIND_SEQUENCES) --no-fork

pytest: fuzz-harness

# ---- rendering (gaits-cosim --viewer, gaits-video) --------------------------------------------
#   make render-deps - the Debian packages rendering needs, apt-installed if missing (as root, or
#                      through sudo); `make test` runs it first. What each is for:
#     libegl1 libegl-mesa0 libgl1-mesa-dri   offscreen frames (video.py): MUJOCO_GL=egl on Mesa's
#                                            software rasterizer llvmpipe, no X server or GPU
#     libgl1 libglx-mesa0 libx11-6 libxrandr2 libxinerama1 libxcursor1 libxi6
#                                            the viewer window: GLX and the X libraries that GLFW
#                                            (the pip wheel's libglfw) loads; libX11 also finds
#                                            the window for --screenshot (x11_window.py)
#     xvfb xdotool                           the viewer's test: an X server without a screen, and
#                                            key presses typed into it, the window moved on it
RENDER_DEBIAN_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libglx-mesa0 libx11-6 libxrandr2 \
                          libxinerama1 libxcursor1 libxi6 xvfb xdotool

render-deps:
	$(call apt_install,$(RENDER_DEBIAN_PACKAGES),render-deps)

# ---- sweeps (gaits-sweep) -------------------------------------------------------------------------
#   make robustness  - runs verification/sweeps/robustness.toml on a LocalCluster of SWEEP_WORKERS
#                      (default: the CPU count) into $(ROBUSTNESS_OUT), resuming what is there, then
#                      rewrites the README's table between <!-- scorecard:begin --> and
#                      <!-- scorecard:end --> (sweep/scorecard.py). Failed cells (exit 1) still give a
#                      scorecard; an interrupted sweep (exit 130) does not: run it again to resume.
#                      SWEEP_ARGS passes more gaits-sweep options, e.g. --scheduler tcp://host:8786.
#   make bench-sweep - sweep/bench.py: the fixed grid verification/sweeps/bench.toml with 1 and then 2
#                      workers, and the scorecard's estimated wall time (target/sweeps/bench/bench.json).
ROBUSTNESS_GRID := verification/sweeps/robustness.toml
ROBUSTNESS_OUT  := target/sweeps/robustness
SWEEP_WORKERS   ?=
SWEEP_ARGS      ?=

.PHONY: robustness bench-sweep

robustness: setup fmu
	$(PY) -m animal_gaits_verify.sweep.cli $(ROBUSTNESS_GRID) --out $(ROBUSTNESS_OUT) \
	  $(if $(SWEEP_WORKERS),--workers $(SWEEP_WORKERS)) $(SWEEP_ARGS) || test $$? -eq 1
	$(PY) -m animal_gaits_verify.sweep.scorecard $(ROBUSTNESS_OUT) --grid $(ROBUSTNESS_GRID) --readme README.md

bench-sweep: setup fmu
	$(PY) -m animal_gaits_verify.sweep.bench --estimate $(ROBUSTNESS_GRID)

# ---- motion folds (gaits-folds) -------------------------------------------------------------------
#   make folds - folds.py: splits the locomotion clips of ../shared/mocap/manifest.csv into 4 folds
#                ($(FOLDS_OUT)/fold1.csv ... fold4.csv: derived from research-only data, so under
#                target/ only), runs the ramp and the turn for every fold x robot x plant with that fold
#                alone as the planner's database, plus the whole manifest for comparison (gaits-sweep on
#                FOLDS_WORKERS, default 1, into $(FOLDS_OUT)/sweep, resuming what is there), and prints
#                the survival table ($(FOLDS_OUT)/survival.md). Fails (exit 1) if a run on a fold fell.
#                Not part of make test: 60 runs, about 6 min on one free core.
FOLDS_OUT     := target/folds
FOLDS_WORKERS ?= 1
FOLDS_ARGS    ?=

.PHONY: folds

folds: setup fmu
	$(PY) -m animal_gaits_verify.folds --run --baseline --out $(FOLDS_OUT) --workers $(FOLDS_WORKERS) $(FOLDS_ARGS)
