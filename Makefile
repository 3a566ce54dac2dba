# The two promises of the README: `make demo` and `make test`, on a fresh machine.
VENV   ?= .venv
PYTHON ?= python3
PY      = $(VENV)/bin/python
CARGO  ?= cargo

.PHONY: demo test setup tools fmus rust-test pytest bench figures sweep tune clean
.PHONY: lint lint-rust lint-python lint-facts
.PHONY: memcheck fuzz fuzz-ci fuzz-build fuzz-replay fuzz-cmin
.PHONY: dist dist-tools test-dist old-userland  # dist/ is also a folder: without this `make dist` would do nothing

## TOOLS: where the tools that are installed once per machine go (fmi-sim, zig,
## cargo-zigbuild, Debian 11's userland, wine's prefix): .tools/ in the clone by default;
## .ci/run keeps them under ~/.cache/flexible-space-robot, outside the clone, and installs
## them from scratch when that cache is missing
TOOLS ?= .tools

## tools: importers the tests run that are not Python packages: the Rust fmi-sim
## (tests/test_fmi_sim.py), installed into $(TOOLS) (a few minutes' build, once)
FMI_SIM_VERSION = 0.7.0
FMI_SIM         = $(TOOLS)/bin/fmi-sim
tools: $(FMI_SIM)
$(FMI_SIM):
	$(CARGO) install fmi-sim --locked --version $(FMI_SIM_VERSION) --root $(TOOLS)

## setup: Python virtual environment from tests/requirements.txt, with the project's own
## package python/ (spacerobot: the master, demo, reproduction, sweep) installed editable;
## its native engine (spacerobot._engine: the crates cosim and python/engine, pyo3) is
## built by maturin (release) and rebuilt when their sources change
ENGINE_SOURCES = $(wildcard cosim/Cargo.toml cosim/src/*.rs python/engine/Cargo.toml python/engine/src/*.rs \
                            importer/src/* importer/Cargo.toml) Cargo.lock
setup: $(VENV)/.engine
$(VENV)/.installed: tests/requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -r tests/requirements.txt
	touch $@
$(VENV)/.engine: $(VENV)/.installed python/pyproject.toml $(ENGINE_SOURCES)
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/pip install --quiet --no-deps --no-build-isolation -e python
	touch $@

## fmus: build the shared objects for this machine and write dist/*.fmu (quick; make demo
## and make test use it)
fmus:
	$(CARGO) run --release --quiet -p packaging

## dist-tools: what `make dist` needs besides Debian's packages (README): the rustup
## targets, and zig (PyPI's ziglang) with cargo-zigbuild (crates.io) in $(TOOLS)
ZIG_VERSION      = 0.16.0
ZIGBUILD_VERSION = 0.25.0
ZIG              = $(TOOLS)/ziglang/ziglang/zig
ZIGBUILD         = $(TOOLS)/bin/cargo-zigbuild
RUST_TARGETS     = x86_64-pc-windows-gnu aarch64-apple-darwin x86_64-apple-darwin aarch64-unknown-linux-gnu
dist-tools: $(ZIG) $(ZIGBUILD)
	rustup target add $(RUST_TARGETS)
$(ZIG):
	$(PYTHON) -m pip install --quiet --target $(TOOLS)/ziglang ziglang==$(ZIG_VERSION)
$(ZIGBUILD):
	$(CARGO) install cargo-zigbuild --locked --version $(ZIGBUILD_VERSION) --root $(TOOLS)

## The environment of the cross builds: cargo-zigbuild and its zig; bindgen (fmi-sys)
## for Windows finds mingw's headers but not libclang's own (mm_malloc.h).
CLANG_INCLUDE ?= $(lastword $(sort $(wildcard /usr/lib/llvm-*/lib/clang/*/include)))
CROSS_ENV = PATH="$(abspath $(TOOLS)/bin):$$PATH" CARGO_ZIGBUILD_ZIG_PATH="$(abspath $(ZIG))" \
            BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu="-I$(CLANG_INCLUDE)"

## dist: the release: dist/*.fmu and the .ssp with binaries for linux64 (glibc 2.17),
## win64 and darwin64 (universal), the platforms of packaging/src/platform.rs
dist: dist-tools
	$(CROSS_ENV) $(CARGO) run --release --quiet -p packaging -- --dist

## test-dist: the cross tests of the FMUs in dist/ (tests/test_portable.py): win64 under
## wine (its prefix in $(TOOLS)/wine), linux64 under Debian 11's own loader (a debootstrap
## into $(TOOLS)/bullseye), darwin64 checked; then FMPy's validation and fmutool -check on them
OLD_USERLAND = $(TOOLS)/bullseye
old-userland: $(OLD_USERLAND)
$(OLD_USERLAND):
	debootstrap --variant=minbase bullseye $@.tmp
	mv $@.tmp $@
test-dist: dist setup $(OLD_USERLAND)
	$(CARGO) build --release --quiet --lib -p fmu-plant -p fmu-controller
	$(CROSS_ENV) OLD_USERLAND=$(abspath $(OLD_USERLAND)) WINEPREFIX=$(abspath $(TOOLS)/wine) \
	    $(PY) -m pytest tests/test_portable.py -q

## demo: set up, build the FMUs, run the open-loop scenario and the paper's Sec. 5
## (IFSM, IFSM-NV, ISM, ISM-NV, disturbance), write out/ (figures 3-13, claims.md)
demo: setup fmus
	$(VENV)/bin/spacerobot-demo --out out
	$(VENV)/bin/spacerobot-reproduce --out out

## figures: regenerate docs/figures/*.png (and out/claims.md) for docs/RESULTS.md
figures: setup fmus
	$(VENV)/bin/spacerobot-reproduce --out out --docs docs/figures

## rust-test: the workspace's Rust tests (release: the physics tests integrate for seconds)
## (the conformance tests load the FMU shared objects, which `cargo test` does not build)
rust-test:
	$(CARGO) build --release --lib -p fmu-plant -p fmu-controller
	$(CARGO) test --workspace --release --exclude spacerobot-engine  # the extension: built by maturin, tested by pytest

## pytest: FMPy (and the other importers') tests on the FMUs in dist/, a test file per
## worker on PYTEST_WORKERS processes (pytest-xdist; 0 runs them in this process)
PYTEST_WORKERS ?= 2
PYTEST_XDIST    = $(if $(filter 0,$(PYTEST_WORKERS)),,-n $(PYTEST_WORKERS) --dist loadfile)
pytest: setup fmus tools
	FMI_SIM=$(abspath $(FMI_SIM)) $(PY) -m pytest tests -q $(PYTEST_XDIST) --ignore=tests/test_portable.py

## test: every test
test: rust-test pytest

## lint: the quality gate .ci/run applies. lint-rust: rustfmt (both workspaces), clippy with
## warnings as errors (function length and complexity limits in clippy.toml; the fuzz
## workspace too), rustdoc without warnings; lint-python: ruff's lint (with its complexity
## and statement limits) and format check; lint-facts: tools/factlint.py (cited paths exist,
## no measured figure in a comment, no over-long Python function, forbid(unsafe_code))
lint: lint-rust lint-python lint-facts
lint-rust:
	$(CARGO) fmt --all --check
	cd fuzz && $(CARGO) fmt --check
	$(CARGO) clippy --workspace --all-targets --quiet -- -D warnings
	cd fuzz && CARGO_TARGET_DIR=../target $(CARGO) clippy --quiet -- -D warnings  # shares the check of the dependencies
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --workspace --quiet
lint-python: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
lint-facts:
	$(PYTHON) tools/factlint.py

## sweep: Monte Carlo robustness study of the closed loop on Dask (IFSM; the controller's
## nominal_* within +-20 %, disturbances 0-5 N.m on d0..d2): out/sweep/sweep.csv, sweep.png,
## summary.md. SWEEP_FLAGS="--scheduler tcp://HOST:8786" runs it on an existing cluster.
SWEEP_RUNS  ?= 1000
SWEEP_FLAGS ?=
sweep: setup fmus
	$(VENV)/bin/spacerobot-sweep --runs $(SWEEP_RUNS) --out out/sweep $(SWEEP_FLAGS)

## tune: optuna over the controller's gains on Dask, each candidate scored on the paper's
## scenario and on TUNE_DRAWS nominal models (lengths +-2 %, the rest +-20 %): out/tune/
## candidates.csv, pareto.png, summary.md. TUNE_FLAGS="--scheduler tcp://HOST:8786" for a cluster.
TUNE_CANDIDATES ?= 200
TUNE_DRAWS      ?= 100
TUNE_FLAGS      ?=
tune: setup fmus
	$(VENV)/bin/spacerobot-tune --candidates $(TUNE_CANDIDATES) --draws $(TUNE_DRAWS) --out out/tune $(TUNE_FLAGS)

## bench: criterion benchmarks, and the paper's 10 s run through the .fmu files inside
## Python on both engines (tools/bench_cosim.py); figures in docs/PERFORMANCE.md
bench: setup fmus
	$(CARGO) build --release --lib -p fmu-plant -p fmu-controller
	$(CARGO) bench -p flexrobot -p fmu-plant -p fmu-controller
	$(PY) tools/bench_cosim.py

## memcheck: 10,000 instantiate/initialise/free cycles per FMU under valgrind memcheck
memcheck:
	CARGO=$(CARGO) tools/memcheck.sh

## fuzz: cargo-fuzz (libFuzzer + ASan) on random FMI call sequences, FUZZ_SECONDS per
## target from the committed corpus fuzz/corpus/<target> (new inputs are added there:
## `make fuzz-cmin` minimises it for a commit, keeping the regression-* inputs);
## fuzz-replay: every committed input once;
## fuzz-ci: fuzz-replay, then FUZZ_CI_SECONDS per target from the corpus (new inputs in
## fuzz/target/corpus-ci, the checkout stays clean); any crash fails (fuzz/README.md)
FUZZ_TARGETS    ?= plant controller plant3 controller3
FUZZ_SECONDS    ?= 600
FUZZ_CI_SECONDS ?= 30
FUZZ_FLAGS      ?= -timeout=10 -rss_limit_mb=2048 -len_control=10 -print_final_stats=1
FUZZ_CARGO       = cd fuzz && RUSTC_BOOTSTRAP=1 $(CARGO) fuzz
fuzz-build:
	$(FUZZ_CARGO) build
fuzz: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p fuzz/corpus/$$t; \
	    echo "== fuzz $$t: $(FUZZ_SECONDS) s from fuzz/corpus/$$t"; \
	    ( $(FUZZ_CARGO) run $$t corpus/$$t -- -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) ) || exit 1; \
	done
fuzz-replay: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	    echo "== replay $$t: $$(ls fuzz/corpus/$$t | wc -l) inputs of fuzz/corpus/$$t"; \
	    ( $(FUZZ_CARGO) run $$t corpus/$$t -- -runs=0 $(FUZZ_FLAGS) ) || exit 1; \
	done
fuzz-ci: fuzz-replay
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p fuzz/target/corpus-ci/$$t; \
	    echo "== fuzz $$t: $(FUZZ_CI_SECONDS) s from fuzz/corpus/$$t"; \
	    ( $(FUZZ_CARGO) run $$t target/corpus-ci/$$t corpus/$$t -- \
	        -max_total_time=$(FUZZ_CI_SECONDS) $(FUZZ_FLAGS) ) || exit 1; \
	done
fuzz-cmin: fuzz-build
	@for t in $(FUZZ_TARGETS); do \
	    keep=fuzz/target/regression/$$t; rm -rf $$keep; mkdir -p $$keep; \
	    cp fuzz/corpus/$$t/regression-* $$keep/ 2>/dev/null || true; \
	    ( $(FUZZ_CARGO) cmin $$t corpus/$$t -- $(FUZZ_FLAGS) ) || exit 1; \
	    cp $$keep/* fuzz/corpus/$$t/ 2>/dev/null || true; \
	done

clean:
	rm -rf dist out $(VENV) .tools python/spacerobot/_engine.*.so  # not a TOOLS outside the clone: it is the machine's
	$(CARGO) clean
