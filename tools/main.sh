#!/usr/bin/env bash
# The main job: build and package every FMU into target/fmus/, then report the arms' modes
# and run each packaged FMU once in fmpy.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh

cargo run -q --release -p flexarm-tools -- package
mkdir -p out
for arm in DeLucaSicilianoArm KhorramiZhengArm; do
    cargo run -q --release -p flexarm-tools -- modes --arm "$arm" | tee "out/$arm-modes.txt"
    .venv/bin/python -m fmpy validate "target/fmus/$arm.fmu"
    .venv/bin/python -m fmpy simulate "target/fmus/$arm.fmu" --output-file "out/$arm.csv"
    echo "simulated $arm: out/$arm.csv"
done
cargo run -q --release -p flexarm-tools -- design-outer-loop | tee out/outer-loop-design.txt
