#!/usr/bin/env bash
# Builds the Python module `mdlsim` into a fresh virtual environment and runs its pytest suite.
# Everything a fresh machine needs is done here: the venv, maturin/numpy/pytest/Ray/pandas/PettingZoo/gymnasium from PyPI,
# the module (maturin develop), the CLI binary the sweep-equality tests compare against. The Ray
# tests start their own local Ray instance on loopback.
#
#   CARGO_TARGET_DIR  where cargo builds (default: target/ in the clone); the venv goes beside it
#   PYTHON            the interpreter to build the venv from (default: python3)
#   MDLSIM_VENV       use this venv directory instead (it is recreated)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$repo/target}"
export CARGO_TARGET_DIR="$target"
python="${PYTHON:-python3}"
venv="${MDLSIM_VENV:-$target/python-venv}"

# Versions that build and pass together (maturin 1.16 is what the module's pyproject requires).
MATURIN="maturin==1.16.0"
NUMPY="numpy==2.2.6"
PYTEST="pytest==8.3.5"
# The Ray backend of mdlsim.sweep is tested against a local cluster (crates/py/tests/test_ray.py).
RAY="ray==2.61.0"
# mdlsim.sweep_frame's optional dependency, tested rather than skipped.
PANDAS="pandas==2.2.3"
# mdlsim.env's PettingZoo environment, tested with PettingZoo's own parallel_api_test.
PETTINGZOO="pettingzoo==1.28.0"
GYMNASIUM="gymnasium==1.4.0"

started=$SECONDS
rm -rf "$venv"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "$MATURIN" "$NUMPY" "$PYTEST" "$RAY" "$PANDAS" "$PETTINGZOO" "$GYMNASIUM"

# The dev profile optimises dependencies at opt-level 3 and the workspace at 1: fast enough for
# the statistical tests, and it shares the artefacts of `cargo test`.
(cd "$repo/crates/py" && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" "$venv/bin/maturin" develop)

# The sweep-equality test runs the CLI on the same grid.
cargo build --quiet --bin mdlsim
export MDLSIM_BIN="$target/debug/mdlsim"

echo "set-up and build: $((SECONDS - started)) s"
"$venv/bin/python" -m pytest -q "$repo/crates/py/tests" "$@"
echo "scripts/test-python.sh: $((SECONDS - started)) s in all"
