#!/usr/bin/env bash
# Runs every test: formatting and lints, the Rust unit and integration tests, then packages
# the FMUs and runs the Python suite (fmpy validate/simulate, C-ABI robustness) against them.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh

echo "== cargo fmt --check"
cargo fmt --all --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --release -- -D warnings
echo "== cargo test"
cargo test --workspace --release
echo "== model descriptions and scenarios up to date"
cargo run -q --release -p flexarm-tools -- xml --check
cargo run -q --release -p flexarm-tools -- scenarios --check
echo "== package the FMUs"
cargo run -q --release -p flexarm-tools -- package
echo "== pytest"
.venv/bin/python -m pytest tests/python -q
