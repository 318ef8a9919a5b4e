#!/usr/bin/env bash
# The main job: build and package every FMU into target/fmus/, run every paper scenario
# through the flexarm master, and write CSVs, figures and report.md to out/reproduce/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cargo run -q --release -p flexarm-tools -- reproduce
# The release files: the FMUs and bundles as a zip and as the `flexarm` wheel (docs/release.md).
.venv/bin/python tools/dist.py
# A user's own FMU (examples/dc-motor, made with fmu-export) driving our arm.
cargo run -q --release -p flexarm-tools -- package-crate examples/dc-motor --out target/user-fmus
cargo run -q --release -p flexarm-tools -- run examples/dc-motor/deluca-motors.ssd -q -o out/reproduce/deluca-motors.csv
cargo run -q --release -p flexarm-tools -- modes --arm DeLucaSicilianoArm | tee out/reproduce/modes.txt
cargo run -q --release -p flexarm-tools -- design-outer-loop --compare=-0.0652,-9.4429 | tee out/reproduce/outer-loop-design.txt
# Every reading of the paper the design can take (docs/controllers.md), against Eq. 48.
cargo run -q --release -p flexarm-tools -- design-outer-loop --table --compare=-0.0652,-9.4429 | tee out/reproduce/outer-loop-table.md
