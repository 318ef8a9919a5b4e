#!/usr/bin/env bash
# Installs what a fresh Debian machine lacks for building and testing flexarm:
# Debian packages (libclang for fmi-sys, fonts, gcc) and a Python venv with the pinned test
# requirements.
set -euo pipefail
cd "$(dirname "$0")/.."

# libclang-dev: bindgen in fmi-sys; fonts-dejavu-core: text in the reproduce figures; unzip: a
# docs command (docs/master.md);
# gcc: the tests compile a third-party FMU written in C; valgrind: the memory-check test;
# rustc-web, cargo-web, rust-web-src, gcc-mingw-w64-x86-64: the win64 FMU binaries (Debian's
# Rust compiles std for x86_64-pc-windows-gnu, mingw-w64 links); wine64: the Windows tests;
# gcc-aarch64-linux-gnu (the target's C headers for bindgen, and the test importer) and
# qemu-user: the aarch64-linux binaries of the FMI 3.0 archives and their tests; lld-22 (LLVM's
# Mach-O linker) and llvm-22 (llvm-lipo, llvm-objdump, llvm-nm): the macOS binaries and their
# structural checks; libtbb12: the Ecos binaries of ecospy (the .ssp bundles in a third master);
# chromium: renders out/reproduce/index.html headless in the tests.
missing=""
for p in libclang-dev fonts-dejavu-core gcc valgrind unzip rustc-web cargo-web rust-web-src \
    gcc-mingw-w64-x86-64 wine64 gcc-aarch64-linux-gnu qemu-user lld-22 llvm-22 libtbb12 chromium; do
    dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "== installing$missing"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

# The venv holds the test packages and the build tools (cargo-zigbuild, zig), both pinned.
if [ ! -x .venv/bin/python ] || ! cat tests/requirements.txt tools/build-requirements.txt \
        | cmp -s - .venv/requirements.txt; then
    echo "== creating .venv with tests/requirements.txt and tools/build-requirements.txt"
    python3 -m venv .venv
    .venv/bin/pip install -q --disable-pip-version-check -r tests/requirements.txt \
        -r tools/build-requirements.txt
    cat tests/requirements.txt tools/build-requirements.txt > .venv/requirements.txt
fi
# flexarm-sweep (python/), editable: the `flexarm-sweep` command runs the tree's code.
if [ ! -x .venv/bin/flexarm-sweep ]; then
    .venv/bin/pip install -q --disable-pip-version-check --no-deps -e python
fi
