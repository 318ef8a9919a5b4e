"""Every path a user gives is taken from the current directory (issue 40): each subcommand run
from a scratch folder outside the checkout, with relative inputs and outputs, writes under
that folder and nowhere else. (`package --arm` and `package-crate` are run this way by
test_arms.py and test_exporter.py; `reproduce --out` shares `package --out`'s resolution and
takes minutes, so it is not run again here.)"""

import shutil

import pytest

from conftest import ROOT, fmu_path, run

FLEXARM = ROOT / "target" / "release" / "flexarm"


@pytest.fixture
def user(tmp_path):
    """A user's folder outside the checkout with an FMU, a system and an input table in it."""
    assert ROOT not in tmp_path.parents
    shutil.copy(fmu_path("DeLucaSicilianoArm"), tmp_path / "arm.fmu")
    (tmp_path / "torque.csv").write_text("time,joint[1].torque\n0,0.1\n1,0.1\n")
    (tmp_path / "results").mkdir()
    return tmp_path


def in_user(user, *args):
    r = run([FLEXARM, *args], cwd=user)
    assert r.returncode == 0, (args, r.stderr)
    return r


def test_run_linearize_and_animate_take_paths_from_the_current_directory(user):
    in_user(user, "run", "arm.fmu", "--stop", "0.3", "--input", "torque.csv", "-q", "-o", "results/arm.csv")
    assert (user / "results" / "arm.csv").stat().st_size > 0
    in_user(user, "linearize", "arm.fmu", "-o", "results/lin.json")
    assert (user / "results" / "lin.json").stat().st_size > 0
    in_user(user, "animate", "results/arm.csv", "--prefix", "arm.", "-o", "results/arm.gif")
    assert (user / "results" / "arm.gif").stat().st_size > 0


def test_package_and_compat_write_under_the_current_directory(user):
    r = in_user(user, "package", "--no-build", "--out", "fmus")
    assert (user / "fmus" / "DeLucaSicilianoArm.fmu").is_file()
    assert (user / "fmus" / "fmi3" / "DeLucaSicilianoArm.fmu").is_file()
    assert (user / "ssp" / "deluca-fig4.ssp").is_file(), r.stdout
    in_user(user, "compat", "-o", "compat")
    assert any((user / "compat").rglob("*.fmu"))
