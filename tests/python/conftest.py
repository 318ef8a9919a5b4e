"""Shared fixtures: the packaged FMUs in target/fmus (made by `flexarm package`)."""

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmus"
PLANTS = ["DeLucaSicilianoArm", "KhorramiZhengArm"]
CONTROLLERS = ["JointTrajectory", "JointPD", "InnerLoop", "TipVelocityFeedback",
               "InversionFeedback", "InversionFeedforward"]
ALL = PLANTS + CONTROLLERS


def fmu_path(name, fmi=2):
    """The packaged FMI 2.0 archive of `name`, or with `fmi=3` its FMI 3.0 archive."""
    path = (FMU_DIR if fmi == 2 else FMU_DIR / "fmi3") / f"{name}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p flexarm-tools -- package` first")
    return path


@pytest.fixture(params=PLANTS)
def plant(request):
    """Path of each packaged plant FMU in turn."""
    return fmu_path(request.param)


@pytest.fixture(params=ALL)
def any_fmu(request):
    """Path of every packaged FMU in turn."""
    return fmu_path(request.param)


def run(args, **kw):
    """Runs a command in a separate process and returns the CompletedProcess."""
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=600, **kw)


FMPY = [sys.executable, "-m", "fmpy"]
