# `make test` is the README's test command and what CI runs: everything a fresh machine needs.
.PHONY: test fmt lint wasm unit python viewer bench

test: fmt lint wasm unit python viewer

fmt:
	cargo fmt --all -- --check

lint:
	cargo clippy --workspace --all-targets -- -D warnings

# mdl-core must build for the browser viewer; adding the target is a no-op once installed.
wasm:
	rustup target add wasm32-unknown-unknown
	cargo build -p mdl-core --target wasm32-unknown-unknown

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
