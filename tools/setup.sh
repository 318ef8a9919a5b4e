#!/usr/bin/env bash
# Installs what a fresh Debian machine lacks for building and testing flexarm:
# Debian packages (libclang for fmi-sys, fonts, gcc) and a Python venv with the pinned test
# requirements.
set -euo pipefail
cd "$(dirname "$0")/.."

# libclang-dev: bindgen in fmi-sys; fonts-dejavu-core: text in the reproduce figures;
# gcc: the tests compile a third-party FMU written in C; valgrind: the memory-check test.
missing=""
for p in libclang-dev fonts-dejavu-core gcc valgrind; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "== installing$missing"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq $missing >/dev/null
fi

if [ ! -x .venv/bin/python ] || ! cmp -s tests/requirements.txt .venv/requirements.txt; then
    echo "== creating .venv with tests/requirements.txt"
    python3 -m venv .venv
    .venv/bin/pip install -q --disable-pip-version-check -r tests/requirements.txt
    cp tests/requirements.txt .venv/requirements.txt
fi
