#!/usr/bin/env bash
# tools/fuzz.sh SECONDS [TARGET...]: every fuzz target (or those named) for SECONDS each, seeded
# from the project's own files, ending with the line "N targets, M executions, K crashes".
#
# The Rust targets (fuzz/fuzz_targets) are libFuzzer through libfuzzer-sys, built with stable
# Rust's SanitizerCoverage flags (what cargo-fuzz passes, without its nightly-only sanitizer):
# coverage-guided, debug assertions and overflow checks on. The sweep spec reader is Python,
# fuzzed by atheris (libFuzzer for Python). Corpora grow in target/fuzz/corpus/<target>
# between runs; what crashes is kept in target/fuzz/artifacts/<target>/ (run the target's
# binary on that file to reproduce it). docs/robustness.md, "Fuzzing".
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
secs=${1:?usage: tools/fuzz.sh SECONDS [TARGET...]}
shift
rust_targets="model_description ssd ssv archive arm_config law_config fmi_plant fmi_controller"
all="$rust_targets sweep_spec"
targets=${*:-$all}
for t in $targets; do
    case " $all " in *" $t "*) ;; *) echo "tools/fuzz.sh: no target '$t' (targets: $all)" >&2; exit 2;; esac
done
[ -f target/fmus/DeLucaSicilianoArm.fmu ] && [ -f target/ssp/deluca-fig4.ssp ] || {
    echo "tools/fuzz.sh: the FMI targets and the seeds need the packaged FMUs: run \`flexarm package\` first" >&2
    exit 2
}

out=target/fuzz
bin=$out/x86_64-unknown-linux-gnu/release
echo "== building the fuzz targets (fuzz/, instrumented)"
# --target: the flags reach the targets only, not build scripts and proc macros.
RUSTFLAGS="--cfg fuzzing -Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cdebug-assertions -Coverflow-checks" \
    cargo build -q --release --manifest-path fuzz/Cargo.toml --target x86_64-unknown-linux-gnu \
    --target-dir "$out" --bins

# Seeds: our own files of each kind (copied in each run; libFuzzer keeps what grows coverage).
seed() {  # seed TARGET FILE...
    local target=$1; shift
    mkdir -p "$out/corpus/$target"
    for f in "$@"; do [ -f "$f" ] && cp "$f" "$out/corpus/$target/seed-$(basename "$f")"; done
    return 0
}
seed model_description modelDescription/*.xml tests/c/*/modelDescription*.xml
seed ssd scenarios/*.ssd
seed arm_config fmu-plant/presets/*.json
seed law_config fmu-controller/presets/*.json
seed sweep_spec sweeps/*.toml
mkdir -p "$out/corpus/ssv" "$out/corpus/archive" "$out/corpus/fmi_plant" "$out/corpus/fmi_controller"
.venv/bin/python - "$out" <<'PY'
import io, pathlib, sys, zipfile
out = pathlib.Path(sys.argv[1]) / "corpus"
# Parameter sets: those inside the bundles.
for ssp in sorted(pathlib.Path("target/ssp").glob("*.ssp")):
    with zipfile.ZipFile(ssp) as z:
        for n in z.namelist():
            if n.endswith(".ssv"):
                (out / "ssv" / f"seed-{ssp.stem}-{pathlib.Path(n).name}").write_bytes(z.read(n))
# Archives: small FMUs of the C models' files (the packaged ones are megabytes), stored and
# deflated, with folders.
for d in sorted(pathlib.Path("tests/c").iterdir()):
    if (d / "modelDescription.xml").exists():
        for method in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
            b = io.BytesIO()
            with zipfile.ZipFile(b, "w", method) as z:
                z.writestr("binaries/", b"")
                z.writestr("modelDescription.xml", (d / "modelDescription.xml").read_bytes())
                z.writestr(f"binaries/linux64/{d.name}.so", b"\x7fELF" + b"\0" * 60)
                z.writestr("resources/data.txt", b"resource")
            (out / "archive" / f"seed-{d.name}-{method}.fmu").write_bytes(b.getvalue())
# FMI call sequences (fmi_driver.rs reads: model, interface, then (op, null flag, args)...):
# a proper run of each interface, so that the fuzzer starts from deep states.
def seq(model, how, ops):
    return bytes([model, how] + [x for op in ops for x in op])
setup, enter, exit_, step = [0, 1, 0, 0, 0, 0, 0], [1, 1], [2, 1], [13, 1, 1, 0, 1]
get, state, restore, ser = [5, 1, 3, 0, 1, 0, 2, 1, 2, 1], [18, 1, 0], [19, 1, 0], [21, 1, 0, 2]
cs2 = [setup, enter, exit_] + [step] * 20 + [get, state, step, restore, ser]
me2 = [setup, enter, exit_, [31, 1], [32, 1], [24, 1, 1], [26, 1, 8], [33, 1, 1]]
cs3 = [[0, 1, 0, 0, 0, 0, 0], [1, 1]] + [[10, 1, 1, 0, 1, 1]] * 20 + [[25, 1, 0], [28, 1, 0, 2]]
me3 = [[0, 1, 0, 0, 0, 0, 0], [1, 1], [15, 1], [16, 1], [18, 1, 1], [20, 1, 8], [17, 1, 1]]
for target, n in (("fmi_plant", 2), ("fmi_controller", 6)):
    for m in range(n):
        for name, how, ops in (("cs2", 16, cs2), ("me2", 18, me2), ("cs3", 17, cs3), ("me3", 19, me3)):
            (out / target / f"seed-{m}-{name}").write_bytes(seq(m, how, ops))
PY

mkdir -p "$out/sweeps"
ln -sfn "$root/target" "$out/target"   # so that a seed's ../target/ssp/x.ssp resolves
total_execs=0; crashes=0; ran=0
for t in $targets; do
    mkdir -p "$out/artifacts/$t"
    before=$(ls "$out/artifacts/$t" | wc -l)
    log="$out/$t.log"
    args=("$out/corpus/$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
          -artifact_prefix="$out/artifacts/$t/")
    set +e
    if [ "$t" = sweep_spec ]; then
        # The interpreter's own memory counts toward the limit.
        .venv/bin/python fuzz/python/sweep_spec.py "$out/sweeps/spec.toml" "${args[@]}" > "$log" 2>&1
    else
        "$bin/$t" "${args[@]}" > "$log" 2>&1
    fi
    status=$?
    set -e
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    execs=${execs:-0}
    found=$(( $(ls "$out/artifacts/$t" | wc -l) - before ))
    if [ "$status" -ne 0 ] && [ "$found" -eq 0 ]; then found=1; fi
    [ "$found" -gt 0 ] && echo "  $t: $found crash(es), see $log and $out/artifacts/$t/" >&2
    printf '  %-18s %9d executions in %ss, %d crashes\n' "$t" "$execs" "$secs" "$found"
    total_execs=$((total_execs + execs)); crashes=$((crashes + found)); ran=$((ran + 1))
done
echo "$ran targets, $total_execs executions, $crashes crashes"
[ "$crashes" -eq 0 ]
