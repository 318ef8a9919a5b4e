"""The export layer for users' models: examples/dc-motor (a DC motor with gearbox and current
limit, written as a user writes an FMU with fmu-export) packaged by `flexarm package-crate`
like any crate of a user's, then checked the way a user's tools check it: FMPy validation in
both FMI versions, the step response against the analytic one, both robustness suites, and a
mixed system with our De Luca arm that runs the same in our master and in FMPy."""

import csv
import os
import shutil
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_EXPORT, ROOT, c_fmu, exports, run
from slave import Slave

FLEXARM = ROOT / "target" / "release" / "flexarm"
OUT = ROOT / "target" / "user-fmus"
CRATE = ROOT / "examples" / "dc-motor"
FMU_EXPORT_CRATE = ROOT / "fmu-export"
# The motor's defaults: R, L, k, n, eta, current limit
R, L, K, N, ETA, LIMIT = 1.0, 0.01, 0.05, 10.0, 0.9, 2.0


@pytest.fixture(scope="module")
def motor(tmp_path_factory):
    """`flexarm package-crate examples/dc-motor` as a user runs it (the default platforms:
    linux64 for glibc 2.17, win64, aarch64-linux, darwin64), from a folder of the user's outside
    the checkout, both paths relative to it."""
    user = tmp_path_factory.mktemp("user")
    r = run([FLEXARM, "package-crate", os.path.relpath(CRATE, user), "--out", os.path.relpath(OUT, user)], cwd=user)
    assert r.returncode == 0, r.stderr
    paths = {2: OUT / "DcMotor.fmu", 3: OUT / "fmi3" / "DcMotor.fmu"}
    wrote = {(user / line.removeprefix("wrote ")).resolve() for line in r.stdout.splitlines()}
    for p in paths.values():
        assert p.resolve() in wrote, r.stdout
    return paths


def test_both_archives_validate_and_carry_every_platform(motor):
    for version, path in motor.items():
        assert validate_fmu(str(path)) == [], version
        names = zipfile.ZipFile(path).namelist()
        folders = {2: [("linux64", "so"), ("win64", "dll"), ("darwin64", "dylib")],
                   3: [("x86_64-linux", "so"), ("x86_64-windows", "dll"), ("aarch64-linux", "so"),
                       ("x86_64-darwin", "dylib"), ("aarch64-darwin", "dylib")]}[version]
        for folder, ext in folders:
            assert f"binaries/{folder}/DcMotor.{ext}" in names
        assert "documentation/index.html" in names


def test_a_users_binaries_export_only_the_fmi_functions(motor, tmp_path):
    """package-crate links a user's crate as it links ours (rustc alone would also export
    every #[no_mangle] of its dependencies, e.g. fmi-sys's callback_log)."""
    for version, path in motor.items():
        zipfile.ZipFile(path).extractall(tmp_path / str(version))
        for lib in (tmp_path / str(version) / "binaries").glob("*/*"):
            names = exports(lib)
            assert "fmu_export_describe" in names, lib
            assert all(FMU_EXPORT.fullmatch(n) for n in names), (lib, sorted(names))


@pytest.mark.parametrize("version", [2, 3])
def test_step_response_is_the_analytic_one(motor, version):
    """1 V on a locked shaft: i(t) = (V/R)(1 - exp(-R t / L)), torque = eta n k i. Co-Simulation
    integrates the held input exactly; CVode (Model Exchange) to its tolerance."""
    t = np.linspace(0.0, 0.05, 51)
    exact = (1.0 / R) * (1.0 - np.exp(-R * t / L))
    cs = simulate_fmu(motor[version], fmi_type="CoSimulation", stop_time=0.05, output_interval=1e-3,
                      start_values={"voltage": 1.0})
    assert np.max(np.abs(cs["current"] - exact)) < 1e-12
    assert np.max(np.abs(cs["shaft.torque"] - ETA * N * K * exact)) < 1e-12
    me = simulate_fmu(motor[version], fmi_type="ModelExchange", stop_time=0.05, output_interval=1e-3,
                      start_values={"voltage": 1.0}, relative_tolerance=1e-8)
    assert np.max(np.abs(me["current"] - exact)) < 1e-6


def test_the_current_limit_clips_the_torque(motor):
    """10 V locked: the winding current goes to 10 A, the torque stops at eta n k i_max."""
    r = simulate_fmu(motor[2], stop_time=0.1, output_interval=1e-3, start_values={"voltage": 10.0})
    assert r["current"][-1] > 9.9
    assert np.max(r["shaft.torque"]) == pytest.approx(ETA * N * K * LIMIT, rel=1e-15)
    below = r["current"] < LIMIT
    assert np.allclose(r["shaft.torque"][below], ETA * N * K * r["current"][below], rtol=1e-15)


@pytest.mark.parametrize("version", [2, 3])
def test_robustness_suites_pass_on_the_users_fmu(motor, version):
    suite = "robustness.py" if version == 2 else "robustness3.py"
    r = run([sys.executable, suite, motor[version]], cwd=ROOT / "tests" / "python", env={"PATH": "/usr/bin:/bin"})
    assert r.returncode == 0, r.stderr
    import json
    report = json.loads(r.stdout.splitlines()[-1])
    bad = {k: v["outcome"] for k, v in report["cases"].items() if v["outcome"] != "ok"}
    assert not bad, bad
    s = report["summary"]
    print(f"DcMotor FMI {version}: {s}")
    assert s["crashes"] == 0 and s["hangs"] == 0 and s["cases"] >= 40


def fmpy_twin(stop, h=1e-3, every=10):
    """examples/dc-motor/deluca-motors.ssd written again with FMPy: Jacobi at 1 ms (every FMU
    reads the others' outputs of the last communication point, then all step)."""
    arm = Slave("DeLucaSicilianoArm", instance="arm")
    m1 = Slave("DcMotor", start={"voltage": 1.0}, instance="motor1", path=OUT / "DcMotor.fmu")
    m2 = Slave("DcMotor", start={"voltage": -0.5, "gear.ratio": 5.0}, instance="motor2",
               path=OUT / "DcMotor.fmu")
    rows = []
    names = ["joint[1].angle", "joint[2].angle", "joint[1].rate", "joint[2].rate"]
    for k in range(int(round(stop / h)) + 1):
        y = dict(zip(names, arm.get(names)))
        tau = (m1.get1("shaft.torque"), m2.get1("shaft.torque"))
        if k % every == 0:
            rows.append([k * h, *[y[n] for n in names], *tau])
        if k == int(round(stop / h)):
            break
        arm.set({"joint[1].torque": tau[0], "joint[2].torque": tau[1]})
        m1.set({"shaft.rate": y["joint[1].rate"]})
        m2.set({"shaft.rate": y["joint[2].rate"]})
        for s in (arm, m1, m2):
            s.step(h)
    for s in (arm, m1, m2):
        s.close()
    return np.array(rows)


def test_the_motors_drive_our_arm_in_the_master_as_in_fmpy(motor, tmp_path):
    out = tmp_path / "motors.csv"
    r = run([FLEXARM, "run", CRATE / "deluca-motors.ssd", "-q", "--stop", "2", "-o", out])
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out)))
    cols = ["time", "arm.joint[1].angle", "arm.joint[2].angle", "arm.joint[1].rate", "arm.joint[2].rate",
            "motor1.shaft.torque", "motor2.shaft.torque"]
    ours = np.array([[float(row[c]) for c in cols] for row in rows])
    twin = fmpy_twin(2.0)
    assert ours.shape == twin.shape
    assert np.max(np.abs(ours[:, 1])) > 0.5, "the motor turned the arm"
    # The back-EMF bounds joint 1 below its no-load rate V / (k n) = 2 rad/s.
    assert 0.5 < np.max(ours[:, 3]) < 2.0
    assert np.max(np.abs(ours - twin)) <= 1e-12


def test_a_copy_of_the_crate_outside_the_checkout_packages_and_is_the_same_motor(motor, tmp_path):
    """docs/own-fmus.md, "Your crate in a folder of your own": the crate copied elsewhere,
    fmu-export named by absolute path, flexarm's Cargo.lock beside it."""
    own = tmp_path / "my-fmus"
    shutil.copytree(CRATE, own / "dc-motor", ignore=shutil.ignore_patterns("target"))
    manifest = own / "dc-motor" / "Cargo.toml"
    text = manifest.read_text()
    assert 'fmu-export = { path = "../../fmu-export" }' in text
    manifest.write_text(text.replace('"../../fmu-export"', f'"{FMU_EXPORT_CRATE}"'))
    shutil.copy(ROOT / "Cargo.lock", own / "dc-motor")
    r = run([FLEXARM, "package-crate", "dc-motor", "--out", "fmus"], cwd=own)
    assert r.returncode == 0, r.stderr
    for version, path in ((2, own / "fmus" / "DcMotor.fmu"), (3, own / "fmus" / "fmi3" / "DcMotor.fmu")):
        assert validate_fmu(str(path)) == [], version
        theirs, ours = (simulate_fmu(str(p), stop_time=0.05, output_interval=1e-3, start_values={"voltage": 10.0})
                        for p in (path, motor[version]))
        for name in ours.dtype.names:
            assert np.array_equal(theirs[name], ours[name]), (version, name)


def test_clear_errors_for_crates_that_are_not_fmus(tmp_path):
    r = run([FLEXARM, "package-crate", tmp_path, "--out", tmp_path / "o"])
    assert r.returncode != 0 and "no Cargo.toml" in r.stderr
    r = run([FLEXARM, "package-crate", ROOT / "tools", "--out", tmp_path / "o", "--platforms", "linux64"])
    assert r.returncode != 0 and "no cdylib target" in r.stderr


@pytest.fixture(scope="module")
def c_motor(tmp_path_factory):
    """tests/c/DcMotor, the C twin `flexarm bench` times our export layer against, as an FMU."""
    d = c_fmu(tmp_path_factory.mktemp("c-motor"), "DcMotor")
    path = d.parent / "DcMotor.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.write(d / "modelDescription.xml", "modelDescription.xml")
        z.write(d / "binaries" / "linux64" / "DcMotor.so", "binaries/linux64/DcMotor.so")
    return path


def test_the_c_twin_of_the_bench_is_the_same_motor(motor, c_motor):
    """The bench's per-call baseline computes what ours computes, or its timings compare
    different work: the same outputs to the last bits under the same inputs, through the
    current limit (2 A, reached at 12 V) and the back EMF."""
    assert validate_fmu(str(c_motor)) == []
    signals = np.array([(0.0, 0.0, 0.0), (0.02, 12.0, 0.0), (0.05, 12.0, 3.0), (0.08, -4.0, -1.0)],
                       dtype=[("time", np.float64), ("voltage", np.float64), ("shaft.rate", np.float64)])
    runs = [simulate_fmu(str(p), fmi_type="CoSimulation", stop_time=0.1, output_interval=1e-3, input=signals,
                         output=["current", "shaft.torque"]) for p in (motor[2], c_motor)]
    ours, theirs = runs
    assert abs(ours["current"]).max() > LIMIT, "the run must pass the current limit"
    for name in ("current", "shaft.torque"):
        assert np.max(np.abs(ours[name] - theirs[name])) < 1e-12, name
