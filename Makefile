# `make test` is the README's test command and what CI runs: everything a fresh machine needs.
.PHONY: test fmt lint unit bench

test: fmt lint unit

fmt:
	cargo fmt --all -- --check

lint:
	cargo clippy --workspace --all-targets -- -D warnings

unit:
	cargo test --workspace

bench:
	cargo bench --bench painter --bench fusion
