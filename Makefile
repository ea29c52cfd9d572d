# `make test` is the README's test command and what CI runs: everything a fresh machine needs.
.PHONY: test fmt lint wasm unit python viewer bench

test: fmt lint wasm unit fuzz-short python viewer

fmt:
	cargo fmt --all -- --check
	cargo fmt --manifest-path fuzz/Cargo.toml --all -- --check

# The layering and dependency checks first (licences allowed, duplicate versions listed): they read
# `cargo metadata` and take a second or two. clippy.toml
# bans the platform's maths (mdl_core::math has it on libm); the docs build with warnings as errors.
lint:
	python3 scripts/check-layering.py
	python3 scripts/check-deps.py
	cargo clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

# mdl-core must build for the browser viewer; adding the targets is a no-op once installed. The
# golden hashes (the scripted simulator run, one mission per experiment) must come out on wasm32
# as they do natively: wasm32-wasip1 test binaries run under Node's WASI (scripts/wasi-run.mjs),
# the machine's Node.js, so no runtime compiles from source.
WASI_RUNNER = node --no-warnings $(CURDIR)/scripts/wasi-run.mjs
wasm:
	rustup target add wasm32-unknown-unknown wasm32-wasip1
	cargo build -p mdl-core --target wasm32-unknown-unknown
	@command -v node >/dev/null || { echo "make wasm: Node.js (node) is needed to run the wasm32 golden tests"; exit 1; }
	CARGO_TARGET_WASM32_WASIP1_RUNNER="$(WASI_RUNNER)" cargo test --target wasm32-wasip1 -p mdl-sim --test determinism
	CARGO_TARGET_WASM32_WASIP1_RUNNER="$(WASI_RUNNER)" cargo test --target wasm32-wasip1 -p mdl-agents --test golden

unit:
	cargo test --workspace

# The Python module: a fresh venv, maturin/numpy/pytest, `maturin develop`, the pytest suite.
python:
	scripts/test-python.sh

# The viewer: the native viewer under Xvfb and the WASM page (built with warnings as errors) in
# headless Chromium, each screenshot checked for maps; the script installs the Debian packages,
# trunk and wasm-bindgen-cli a fresh machine lacks.
viewer:
	scripts/test-viewer.sh

bench:
	cargo bench --bench painter --bench fusion --bench sim --bench mission
	cargo bench -p mdl-viewer --bench scrub

# ---- Fuzzing (fuzz/, a workspace of its own; fuzz/README.md) -------------------------------------
# libFuzzer on the pinned stable toolchain: no cargo-fuzz, no nightly. The fuzz binaries and every
# crate they link are built with the coverage instrumentation cargo-fuzz would ask rustc for minus
# the sanitizer (which needs nightly), into a target dir of their own; `--target` keeps the flags
# off build scripts and proc macros. Each target runs FUZZ_RUNS inputs, starting from the seed
# corpus fuzz/corpus/<target>/ and growing its corpus in $(FUZZ_DIR)/corpus/<target>/ (not
# committed); a crash, a hang over FUZZ_TIMEOUT seconds or an input over the memory cap stops that
# target and leaves the input in $(FUZZ_DIR)/artifacts/<target>/.
FUZZ_TARGETS ?= scenario_run overrides_apply message_decode message_mutate recording_read recording_json paint_statement
FUZZ_RUNS ?= 1000000
FUZZ_SHORT_RUNS ?= 2000
FUZZ_TIMEOUT ?= 10
FUZZ_RSS_MB ?= 2048
FUZZ_MALLOC_MB ?= 1024
FUZZ_ARGS ?=
RUNS ?= $(FUZZ_RUNS)
FUZZ_DIR ?= $(or $(CARGO_TARGET_DIR),$(CURDIR)/target)/fuzz
FUZZ_TRIPLE := $(shell rustc -vV | sed -n 's/^host: //p')
FUZZ_RUSTFLAGS := -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
	-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
	-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing
FUZZ_BIN = $(FUZZ_DIR)/$(FUZZ_TRIPLE)/release

.PHONY: fuzz fuzz-build fuzz-run fuzz-instrumented-short fuzz-short fuzz-regressions fuzz-seeds fuzz-lint

fuzz-build:
	RUSTFLAGS="$(FUZZ_RUSTFLAGS)" cargo build --manifest-path fuzz/Cargo.toml --release \
		--features libfuzzer $(foreach t,$(FUZZ_TARGETS),--bin $(t)) --target $(FUZZ_TRIPLE) \
		--target-dir $(FUZZ_DIR)

# `make fuzz` runs every target for FUZZ_RUNS inputs; FUZZ_TARGETS=x picks some.
fuzz: fuzz-build
	$(MAKE) fuzz-run RUNS=$(FUZZ_RUNS)

# Every target runs even when an earlier one found something; the run fails at the end if any did.
fuzz-run:
	@failed=; for t in $(FUZZ_TARGETS); do \
		case $$t in \
			scenario_run|overrides_apply) dict=-dict=fuzz/dict/scenario.dict ;; \
			recording_*) dict=-dict=fuzz/dict/recording.dict ;; \
			*) dict= ;; \
		esac; \
		mkdir -p $(FUZZ_DIR)/corpus/$$t $(FUZZ_DIR)/artifacts/$$t; \
		echo "== fuzz $$t: $(RUNS) inputs"; \
		$(FUZZ_BIN)/$$t -runs=$(RUNS) -timeout=$(FUZZ_TIMEOUT) -rss_limit_mb=$(FUZZ_RSS_MB) \
			-malloc_limit_mb=$(FUZZ_MALLOC_MB) -print_final_stats=1 \
			-artifact_prefix=$(FUZZ_DIR)/artifacts/$$t/ $$dict $(FUZZ_ARGS) \
			$(FUZZ_DIR)/corpus/$$t fuzz/corpus/$$t || failed="$$failed $$t"; \
	done; \
	if [ -n "$$failed" ]; then echo "== findings in:$$failed (inputs in $(FUZZ_DIR)/artifacts/)"; exit 1; fi

# The instrumented short budget: the same binaries, FUZZ_SHORT_RUNS inputs each.
fuzz-instrumented-short: fuzz-build
	$(MAKE) fuzz-run RUNS=$(FUZZ_SHORT_RUNS)

# The short budget in `make test`: no instrumented build (that costs more than five minutes on a
# fresh two-core machine, fuzz/README.md), but every regression input and every seed plus a fixed
# set of mutants of them (MDL_FUZZ_SEEDED per target) through the same target functions. It fails
# while a saved regression input still fails.
fuzz-short:
	cargo test --manifest-path fuzz/Cargo.toml --target-dir $(or $(CARGO_TARGET_DIR),target)

# Only the saved crash inputs (they pass once their bugs are fixed).
fuzz-regressions:
	cargo test --manifest-path fuzz/Cargo.toml --target-dir $(or $(CARGO_TARGET_DIR),target) \
		--test regressions

# Clippy for the fuzz crate, a workspace of its own: not in `make test`, where it would build the
# fuzz workspace's dependencies a second time (run it after changing fuzz/).
fuzz-lint:
	cargo fmt --manifest-path fuzz/Cargo.toml --all -- --check
	cargo clippy --manifest-path fuzz/Cargo.toml --target-dir $(or $(CARGO_TARGET_DIR),target) \
		--all-targets -- -D warnings

# Rewrites the seed corpus from the shipped scenarios, a short mission and its recording.
fuzz-seeds:
	mkdir -p $(FUZZ_DIR)
	cargo run --bin mdlsim -- run exp1-rectangle --set time_limit=30 \
		--record $(FUZZ_DIR)/exp1-rectangle.mcap
	cargo run --bin mdlsim -- run fuzz/corpus/scenario_run/every-table.toml \
		--record $(FUZZ_DIR)/every-table.mcap
	cargo run --manifest-path fuzz/Cargo.toml --target-dir $(or $(CARGO_TARGET_DIR),target) \
		--bin seeds -- fuzz/corpus $(FUZZ_DIR)/exp1-rectangle.mcap $(FUZZ_DIR)/every-table.mcap
