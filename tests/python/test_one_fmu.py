"""`flexarm run MODEL.fmu`: one FMU alone, as users of `fmpy simulate` and fmusim run it
first (issue 40): each of our 16 archives and the C FMUs of tests/c, its DefaultExperiment or
the options, `--input CSV` for its inputs, and held against FMPy's `simulate_fmu` of the same
FMU (where FMPy loads it); a file that is none of an SSD, an SSP and an FMU gets one line."""

import os
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_csv, read_model_description, simulate_fmu

from conftest import ALL, ROOT, c_fmu, fmu_path, run

FLEXARM = ROOT / "target" / "release" / "flexarm"


def alone(path, tmp_path, *args):
    out = tmp_path / "alone.csv"
    r = run([FLEXARM, "run", path, "-q", "-o", out, *args])
    assert r.returncode == 0, r.stderr
    return read_csv(str(out))


def against_fmpy(path, ours, instance, **kw):
    """The largest difference of any output between our run and FMPy's `simulate_fmu` of the
    same FMU at our run's step (Co-Simulation), at every row."""
    md = read_model_description(str(path))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"
               and v.type in ("Real", "Float64")]
    h = float(ours["time"][1] - ours["time"][0])
    theirs = simulate_fmu(str(path), start_time=float(ours["time"][0]), stop_time=float(ours["time"][-1]),
                          step_size=h, output_interval=h, output=outputs, fmi_type="CoSimulation", **kw)
    assert len(theirs) == len(ours), (len(theirs), len(ours))
    assert np.allclose(theirs["time"], ours["time"], rtol=0, atol=1e-12)
    return max(float(np.max(np.abs(theirs[n] - ours[f"{instance}.{n}"]))) for n in outputs)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ALL)
def test_each_archive_runs_alone_as_in_fmpy(tmp_path, name, fmi):
    path = fmu_path(name, fmi)
    ours = alone(path, tmp_path, "--stop", "0.5", "--step", "1e-3")
    # The instance is named after the file's stem; every output is recorded.
    md = read_model_description(str(path))
    outputs = {f"{name}.{v.name}" for v in md.modelVariables if v.causality == "output"}
    assert set(ours.dtype.names) == {"time"} | outputs
    assert ours["time"][-1] == pytest.approx(0.5, abs=1e-12)
    worst = against_fmpy(path, ours, name)
    print(f"{name} FMI {fmi}: max |ours - FMPy| = {worst:.3g}")
    assert worst < 1e-12


# tests/c's FMUs and the FMI versions each has. FMPy loads every function of an FMI version,
# so it loads only those that define them all (DcMotor); the others are run alone and checked
# against their own descriptions.
C_FMUS = [("BouncingBall", 2), ("BouncingBall", 3), ("DcMotor", 2), ("Integrator", 2), ("Spring3", 3),
          ("Stair", 2), ("Stair", 3)]
FMPY_LOADS = {"DcMotor"}


@pytest.mark.parametrize("model,version", C_FMUS, ids=[f"{m}-{v}" for m, v in C_FMUS])
def test_third_party_c_fmus_run_alone(tmp_path, model, version):
    d = c_fmu(tmp_path, model, version)
    md = read_model_description(str(d))
    default = md.defaultExperiment
    has_default = default is not None and default.stopTime is not None
    ours = alone(d, tmp_path, *([] if has_default else ["--stop", "1", "--step", "0.01"]))
    outputs = {f"{d.name}.{v.name}" for v in md.modelVariables if v.causality == "output"}
    assert set(ours.dtype.names) == {"time"} | outputs
    assert all(np.all(np.isfinite(ours[n])) for n in outputs)
    stop = float(default.stopTime) if has_default else 1.0
    if model == "Stair":
        # It asks to end the simulation at 9 s (tests/c/Stair): the run ends there.
        stop = 9.0
    assert ours["time"][-1] == pytest.approx(stop, abs=1e-9)
    if has_default:
        # Its DefaultExperiment's step, where the options are silent.
        assert ours["time"][1] - ours["time"][0] == pytest.approx(float(default.stepSize), rel=1e-9)
    if model in FMPY_LOADS:
        worst = against_fmpy(d, ours, d.name)
        print(f"{model} FMI {version}: max |ours - FMPy| = {worst:.3g}")
        assert worst < 1e-12


@pytest.mark.parametrize("fmi", [2, 3])
def test_input_csv_drives_the_arm_as_fmpys_input(tmp_path, fmi):
    path = fmu_path("DeLucaSicilianoArm", fmi)
    table = tmp_path / "torque.csv"
    table.write_text("time,joint[1].torque,DeLucaSicilianoArm.joint[2].torque\n"
                     "0,0,0\n0.3,0.2,-0.05\n0.3,0.1,-0.05\n1,0.1,0.02\n")
    ours = alone(path, tmp_path, "--stop", "1", "--step", "1e-3", "--input", table)
    signal = np.array([(0.0, 0.0, 0.0), (0.3, 0.2, -0.05), (0.3, 0.1, -0.05), (1.0, 0.1, 0.02)],
                      dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    worst = against_fmpy(path, ours, "DeLucaSicilianoArm", input=signal)
    print(f"FMI {fmi}: max |ours - FMPy| with the input table = {worst:.3g}")
    assert worst < 1e-12
    # The arm moved: the table reached it.
    assert np.max(np.abs(ours["DeLucaSicilianoArm.joint[1].angle"])) > 1e-3


def test_model_exchange_alone_under_continuous_coupling(tmp_path):
    """FMI 3.0 Model Exchange, integrated by the master, against the Co-Simulation run."""
    path = fmu_path("DeLucaSicilianoArm", 3)
    table = tmp_path / "torque.csv"
    table.write_text("time,joint[1].torque\n0,0.1\n1,0.1\n")
    cs = alone(path, tmp_path, "--stop", "1", "--step", "1e-3", "--input", table)
    me = alone(path, tmp_path, "--stop", "1", "--step", "1e-3", "--input", table, "--coupling", "continuous",
               "--tolerance", "1e-9")
    angle = "DeLucaSicilianoArm.joint[1].angle"
    assert np.max(np.abs(cs[angle])) > 1e-2
    assert np.max(np.abs(me[angle] - cs[angle])) < 1e-6


def test_input_table_errors_name_the_column(tmp_path):
    path = fmu_path("DeLucaSicilianoArm")
    for text, says in [("time,joint[1].angle\n0,1\n", "is a output, not an input"),
                       ("time,nothing\n0,1\n", "nothing"),
                       ("t,joint[1].torque\n0,1\n", "the first column must be 'time'")]:
        table = tmp_path / "in.csv"
        table.write_text(text)
        r = run([FLEXARM, "run", path, "-q", "-o", tmp_path / "o.csv", "--input", table])
        assert r.returncode == 1 and says in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_a_file_that_is_none_of_the_three_gets_one_line(tmp_path):
    (tmp_path / "notes.txt").write_text("hello\n")
    (tmp_path / "data.bin").write_bytes(bytes(range(256)))
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as z:
        z.writestr("readme.txt", "not an FMU")
    (tmp_path / "fake.fmu").write_text("not a zip")
    (tmp_path / "folder").mkdir()
    for name, says in [("notes.txt", "is none of an SSP system description (.ssd), an SSP bundle (.ssp) and an FMU"),
                       ("data.bin", "is none of"), ("other.zip", "is none of"), ("folder", "is none of"),
                       ("fake.fmu", "is not a zip archive, as an .fmu must be")]:
        r = run([FLEXARM, "run", tmp_path / name, "-q", "-o", tmp_path / "o.csv"])
        assert r.returncode == 1, (name, r.stderr)
        assert r.stderr.startswith("flexarm: error: ") and r.stderr.count("\n") == 1, (name, r.stderr)
        assert says in r.stderr, (name, r.stderr)
    # A FIFO is refused before it is opened (opening one waits for a writer forever).
    os.mkfifo(tmp_path / "pipe.ssd")
    r = subprocess.run([str(FLEXARM), "run", str(tmp_path / "pipe.ssd"), "-q", "-o", str(tmp_path / "o.csv")],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 1 and "not a regular file" in r.stderr and r.stderr.count("\n") == 1, r.stderr
