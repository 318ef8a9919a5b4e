"""What each packaged FMU carries, and where its binaries load: linux64 built for the glibc
2.17 baseline (manylinux2014), win64 cross-built with mingw-w64 and run under wine64 by a
small C importer (tests/c/importer, FMI 2.0 and FMI 3.0), whose results must equal those of
the same importer built for Linux, bit for bit, in both FMI versions."""

import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from conftest import ALL, FMU_EXPORT, IMPORTER, ROOT, Unpacked, exports, fmu_path, unpack, windows_path

PRNG = ROOT / "tests" / "c" / "wine-prng" / "prng.c"
WINE = shutil.which("wine64") or "/usr/lib/wine/wine64"
# What a Rust cdylib built with mingw-w64 may import: Windows itself, nothing else.
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "bcryptprimitives.dll", "advapi32.dll",
               "userenv.dll", "ws2_32.dll", "bcrypt.dll", "api-ms-win-core-synch-l1-2-0.dll"}


@pytest.mark.parametrize("name", ALL)
def test_every_fmu_carries_linux64_win64_and_darwin64(name):
    with zipfile.ZipFile(fmu_path(name)) as z:
        files = set(z.namelist())
    md = read_model_description(fmu_path(name))
    ident = md.coSimulation.modelIdentifier
    assert f"binaries/linux64/{ident}.so" in files
    assert f"binaries/win64/{ident}.dll" in files
    assert f"binaries/darwin64/{ident}.dylib" in files  # checked in test_darwin.py
    # The FMI 3.0 archive: the same two binaries under FMI 3.0's platform tuples.
    with zipfile.ZipFile(fmu_path(name, 3)) as z3:
        assert z3.read(f"binaries/x86_64-linux/{ident}.so") == zipfile.ZipFile(fmu_path(name)).read(
            f"binaries/linux64/{ident}.so")
        assert z3.read(f"binaries/x86_64-windows/{ident}.dll") == zipfile.ZipFile(fmu_path(name)).read(
            f"binaries/win64/{ident}.dll")


@pytest.mark.parametrize("name", ALL)
def test_linux64_needs_at_most_glibc_2_17(name, tmp_path):
    lib = next((unpack(name, tmp_path) / "binaries" / "linux64").glob("*.so"))
    symbols = subprocess.run(["objdump", "-T", lib], capture_output=True, text=True, check=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", symbols)}
    assert versions, "no versioned glibc symbols: not a dynamically linked glibc binary?"
    newest = max(versions)
    assert newest <= (2, 17), f"{name} needs GLIBC_{'.'.join(map(str, newest))}"


@pytest.mark.parametrize("name", ALL)
def test_win64_imports_only_windows_itself(name, tmp_path):
    dll = next((unpack(name, tmp_path) / "binaries" / "win64").glob("*.dll"))
    dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", dll], capture_output=True, text=True,
                          check=True).stdout
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", dump)}
    assert "kernel32.dll" in imports
    assert imports <= SYSTEM_DLLS, imports - SYSTEM_DLLS


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ALL)
def test_every_binary_exports_only_the_fmi_functions(name, fmi, tmp_path):
    libs = [p for p in (unpack(name, tmp_path, fmi) / "binaries").glob("*/*")
            if p.suffix in (".so", ".dll", ".dylib")]
    # FMI 2.0: linux64, win64, darwin64 (universal); FMI 3.0: x86_64-linux, x86_64-windows,
    # aarch64-linux, x86_64-darwin, aarch64-darwin.
    assert len(libs) == (3 if fmi == 2 else 5), libs
    for lib in libs:
        names = exports(lib)
        assert {"fmi2Instantiate", "fmi3InstantiateCoSimulation", "fmu_export_describe"} <= names, lib
        stray = {n for n in names if not FMU_EXPORT.fullmatch(n)}
        assert not stray, f"{lib.relative_to(tmp_path)} exports {sorted(stray)}"


@pytest.fixture(scope="module")
def importers(tmp_path_factory):
    """The C importer built for Linux and for Windows, the test-only ProcessPrng stand-in
    beside the .exe, and a Wine prefix of the test's own."""
    d = tmp_path_factory.mktemp("importer")
    subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-o", d / "importer", IMPORTER, "-ldl", "-lm"], check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Werror", "-o", d / "importer.exe", IMPORTER],
                   check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-shared", "-o", d / "bcryptprimitives.dll", PRNG,
                    "-ladvapi32"], check=True)
    env = dict(os.environ, WINEPREFIX=str(d / "wineprefix"), WINEDEBUG="-all",
               WINEDLLOVERRIDES="bcryptprimitives=n,b;mscoree=;mshtml=")
    return d, env


def plan_for(lines, path):
    path.write_text("\n".join(lines) + "\n")
    return path


def run_both(importers, tmp_path, make_plan):
    """Runs the plan built by make_plan(platform) natively and under wine64; returns both
    outputs."""
    d, env = importers
    out = {}
    for platform in ("linux64", "win64"):
        plan = plan_for(make_plan(platform), tmp_path / f"plan-{platform}.txt")
        cmd = [d / "importer", plan] if platform == "linux64" else [WINE, d / "importer.exe", windows_path(plan)]
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, f"{platform}: {r.stdout[-2000:]}{r.stderr[-2000:]}"
        out[platform] = r.stdout
    return out


@pytest.mark.parametrize("fmi", [2, 3])
def test_robustness_subset_on_every_dll(importers, tmp_path, fmi):
    fmus = [Unpacked(n, tmp_path, fmi) for n in ALL]

    def plan(platform):
        return [f.fmu_line(f.ident, platform, command="robust") for f in fmus]

    out = run_both(importers, tmp_path, plan)
    word = "robust " if fmi == 2 else "robust3 "
    for platform, text in out.items():
        assert "FAIL" not in text, f"{platform}:\n{text}"
        assert text.count(word) == len(ALL), text
    print(out["win64"])


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ["DeLucaSicilianoArm", "KhorramiZhengArm"])
def test_open_loop_is_bit_identical_on_windows(importers, tmp_path, name, fmi):
    """2000 steps of the arm under two rational torques, on linux64 and under Wine, through
    the FMI 2.0 archive and through the FMI 3.0 one: all four the same bits."""
    arm = Unpacked(name, tmp_path, fmi)
    states = [n for n in arm.vr if n.endswith((".angle", ".rate", ".q"))]

    def plan(platform):
        return [arm.fmu_line("arm", platform), "init",
                f"input arm {arm.vr['joint[1].torque']} 0.02 2.0",
                f"input arm {arm.vr['joint[2].torque']} 0.004 3.0"] + \
               [f"record arm {arm.vr[s]}" for s in states] + ["run 0.001 2000"]

    out = run_both(importers, tmp_path, plan)
    rows = out["linux64"].splitlines()
    assert len(rows) == 2000 and float(rows[-1].split(",")[1]) != 0.0
    assert out["win64"] == out["linux64"]
    OPEN_LOOP[(name, fmi)] = out["linux64"]
    if (name, 2) in OPEN_LOOP and (name, 3) in OPEN_LOOP:
        assert OPEN_LOOP[(name, 2)] == OPEN_LOOP[(name, 3)], "FMI 3.0 and FMI 2.0 differ"


OPEN_LOOP = {}


def test_de_luca_pd_loop_is_bit_identical_on_windows(importers, tmp_path):
    """Three FMUs in one Windows process: the De Luca arm, the Eq. 38 reference and the joint
    PD of Fig. 5, 12 s at 1 ms."""
    arm = Unpacked("DeLucaSicilianoArm", tmp_path)
    ref = Unpacked("JointTrajectory", tmp_path)
    pd = Unpacked("JointPD", tmp_path)
    gains = {"joint[1].kp": 1.0, "joint[2].kp": 0.04, "joint[1].kd": 2.0, "joint[2].kd": 0.4}
    targets = {"joint[1].end": 0.7853981633974483, "joint[2].end": 0.7853981633974483, "travelTime": 8.0}

    def plan(platform):
        lines = [arm.fmu_line("arm", platform), ref.fmu_line("reference", platform), pd.fmu_line("pd", platform)]
        lines += [f"set reference {ref.vr[k]} {v!r}" for k, v in targets.items()]
        lines += [f"set pd {pd.vr[k]} {v!r}" for k, v in gains.items()]
        lines.append("init")
        lines += [f"link arm {arm.vr[n]} pd {pd.vr[n]}" for n in arm.vr if n in pd.inputs()]
        for n in ref.vr:
            if n + "Ref" in pd.vr:
                lines.append(f"link reference {ref.vr[n]} pd {pd.vr[n + 'Ref']}")
        lines += [f"link pd {pd.vr[f'joint[{i}].torque']} arm {arm.vr[f'joint[{i}].torque']}" for i in (1, 2)]
        lines += [f"record arm {arm.vr[s]}" for s in ("joint[1].angle", "joint[2].angle", "link[2].tip.x")]
        lines.append("run 0.001 12000")
        return lines

    out = run_both(importers, tmp_path, plan)
    last = [float(x) for x in out["linux64"].splitlines()[-1].split(",")]
    assert abs(last[1] - 0.785) < 0.05, last  # joint 1 reached the 45 deg target
    assert out["win64"] == out["linux64"]


# --- aarch64-linux (FMI 3.0 archives only: FMI 2.0 has no folder for it) -------------------

QEMU = shutil.which("qemu-aarch64") or "/usr/bin/qemu-aarch64"
ARM_SYSROOT = "/usr/aarch64-linux-gnu"


@pytest.fixture(scope="module")
def arm_importer(tmp_path_factory):
    """The same C importer built for aarch64 Linux, run by qemu-user."""
    d = tmp_path_factory.mktemp("arm-importer")
    # -ffp-contract=off: GCC fuses a*b+c into one FMA on aarch64 by default, which would change
    # the importer's own input signal in the last bit (the FMUs are Rust: never contracted).
    subprocess.run(["aarch64-linux-gnu-gcc", "-O2", "-Wall", "-Werror", "-ffp-contract=off", "-o", d / "importer",
                    IMPORTER, "-ldl", "-lm"], check=True)
    return d / "importer"


@pytest.mark.parametrize("name", ALL)
def test_fmi3_archives_carry_aarch64_linux_for_glibc_2_17(name, tmp_path):
    d = unpack(name, tmp_path, 3)
    ident = read_model_description(str(d)).coSimulation.modelIdentifier
    lib = d / "binaries" / "aarch64-linux" / f"{ident}.so"
    header = subprocess.run(["aarch64-linux-gnu-objdump", "-f", lib], capture_output=True, text=True,
                            check=True).stdout
    assert "aarch64" in header
    symbols = subprocess.run(["aarch64-linux-gnu-objdump", "-T", lib], capture_output=True, text=True,
                             check=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", symbols)}
    assert versions and max(versions) <= (2, 17), max(versions)
    assert not (unpack(name, tmp_path / "fmi2") / "binaries" / "aarch64-linux").exists()


def run_arm(importer, plan_lines, path):
    plan = plan_for(plan_lines, path)
    r = subprocess.run([QEMU, "-L", ARM_SYSROOT, importer, plan], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return r.stdout


def arm_line(f, instance, command="fmu3"):
    lib = f.dir / "binaries" / "aarch64-linux" / f"{f.ident}.so"
    return f"{command} {instance} {lib} {f.md.guid} {f.dir / 'resources'}/"


def test_fmi3_robustness_subset_on_aarch64(arm_importer, tmp_path):
    fmus = [Unpacked(n, tmp_path, 3) for n in ALL]
    out = run_arm(arm_importer, [arm_line(f, f.ident, "robust3") for f in fmus], tmp_path / "plan.txt")
    assert "FAIL" not in out and out.count("robust3 ") == len(ALL), out


@pytest.mark.parametrize("name", ["DeLucaSicilianoArm", "KhorramiZhengArm"])
def test_open_loop_on_aarch64_equals_x86_64(importers, arm_importer, tmp_path, name):
    """The FMI 3.0 arm under qemu-aarch64, 2000 steps: the same bits as on x86-64 (the models'
    functions come from the libm crate; Rust does not contract a*b+c into FMA)."""
    arm = Unpacked(name, tmp_path, 3)
    states = [n for n in arm.vr if n.endswith((".angle", ".rate", ".q"))]
    body = ["init", f"input arm {arm.vr['joint[1].torque']} 0.02 2.0",
            f"input arm {arm.vr['joint[2].torque']} 0.004 3.0"] + \
           [f"record arm {arm.vr[s]}" for s in states] + ["run 0.001 2000"]
    on_arm = run_arm(arm_importer, [arm_line(arm, "arm")] + body, tmp_path / "plan-arm.txt")
    d, env = importers
    native = subprocess.run([d / "importer", plan_for([arm.fmu_line("arm", "linux64")] + body,
                                                      tmp_path / "plan-x86.txt")],
                            capture_output=True, text=True, timeout=600)
    assert native.returncode == 0, native.stderr
    assert len(on_arm.splitlines()) == 2000
    assert on_arm == native.stdout
