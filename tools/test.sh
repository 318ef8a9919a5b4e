#!/usr/bin/env bash
# Runs every test: formatting and lints, the generated files up to date, packages the FMUs,
# the Rust unit and integration tests, then the Python suite against the packaged FMUs
# (fmpy validate/simulate, controllers, closed loops, the master, C-ABI robustness, and the
# documents' commands, paths, options and quoted numbers: tests/python/test_docs.py), every
# fuzz target briefly, and the benchmark harness.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh

echo "== cargo fmt --check"
cargo fmt --all --check
cargo fmt --manifest-path fuzz/Cargo.toml --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --release -- -D warnings
echo "== the export crate's documentation (the users' guide) and the arm library's build without warnings"
RUSTDOCFLAGS="-D warnings" cargo doc -q --no-deps -p fmu-export -p model-description -p fmu-plant
echo "== model descriptions and scenarios up to date"
cargo run -q --release -p flexarm-tools -- xml --check
cargo run -q --release -p flexarm-tools -- scenarios --check
echo "== package the FMUs and reproduce the papers (out/reproduce/report.md, which the README quotes)"
cargo run -q --release -p flexarm-tools -- reproduce -q
echo "== cargo test (the master's long run uses the packaged FMUs)"
cargo test --workspace --release
echo "== pytest"
.venv/bin/python -m pytest tests/python -q
echo "== fuzzing, briefly: every target 10 s from its corpus (tools/fuzz.sh; docs/robustness.md)"
tools/fuzz.sh 10
echo "== benchmark harness, short mode (keeps it working; asserts no timing)"
cargo run -q --release -p flexarm-tools -- bench --short
