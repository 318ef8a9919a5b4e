"""Arms of a user's own: `flexarm package --arm FILE` as a user runs it on the two shipped
examples (examples/arms/), then the archives checked the way a user's tools check them: FMPy
validation in both FMI versions, the variable table the file implies, both interfaces, the
physics the configuration asks for (gravity, friction, end stops), and clear refusals of bad
files."""

import shutil
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import ROOT, fmi3_counts, fmu_path, run

FLEXARM = ROOT / "target" / "release" / "flexarm"
EXAMPLES = ROOT / "examples" / "arms"


def package(out, file, *extra):
    r = run([FLEXARM, "package", "--arm", file, "--platforms", "linux64", "--out", out, *extra])
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def arms(tmp_path_factory):
    """Both example arms packaged as a user does it: from a folder of theirs outside the
    checkout, the arm file and the output folder given relative to it."""
    user = tmp_path_factory.mktemp("user")
    for name in ("ThreeLinkArm", "KhorramiZhengArm4"):
        shutil.copy(EXAMPLES / f"{name}.json", user)
        r = run([FLEXARM, "package", "--arm", f"{name}.json", "--platforms", "linux64", "--out", "arms"], cwd=user)
        assert r.returncode == 0, r.stderr
        assert f"wrote arms/{name}.fmu" in r.stdout and f"wrote arms/fmi3/{name}.fmu" in r.stdout, r.stdout
    return user / "arms"


@pytest.mark.parametrize("name", ["ThreeLinkArm", "KhorramiZhengArm4"])
def test_both_versions_validate_and_carry_the_file(arms, name):
    for path in (arms / f"{name}.fmu", arms / "fmi3" / f"{name}.fmu"):
        assert validate_fmu(str(path)) == [], path
        with zipfile.ZipFile(path) as z:
            assert z.read("resources/arm.json") == (EXAMPLES / f"{name}.json").read_bytes()


@pytest.mark.parametrize("name", ["ThreeLinkArm", "KhorramiZhengArm4"])
def test_fmi3_count_functions_equal_the_xml(arms, name):
    """An arm of one's own declares two end-stop indicators per joint; the FMI 3.0 count
    functions answer the XML's numbers."""
    md = read_model_description(str(arms / "fmi3" / f"{name}.fmu"))
    joints = sum(v.name.endswith(".torque") for v in md.modelVariables)
    early, late, xml = fmi3_counts(arms / "fmi3" / f"{name}.fmu")
    assert early == late == xml and xml[1] == 2 * joints, (early, late, xml)


def test_the_table_is_the_files_arm(arms):
    md = read_model_description(str(arms / "ThreeLinkArm.fmu"))
    names = {v.name: v for v in md.modelVariables}
    assert [n for n in names if n.endswith(".torque")] == [f"joint[{i}].torque" for i in (1, 2, 3)]
    modes = sorted(n for n in names if n.startswith("link[") and n.endswith("].q"))
    assert modes == ["link[2].mode[1].q", "link[2].mode[2].q", "link[3].mode[1].q"]
    assert len(md.derivatives) == 2 * (3 + 3)
    assert float(names["gravity"].start) == 9.81
    assert names["joint[2].limit.enabled"].start in ("true", True)
    assert md.guid != read_model_description(str(fmu_path("DeLucaSicilianoArm"))).guid


def test_more_clamped_free_modes_keep_the_lower_frequencies(arms):
    """Clamped-free shapes are the beam's own eigenfunctions: a fourth mode adds frequencies
    without moving the first two (the preset's)."""
    four = read_model_description(str(arms / "KhorramiZhengArm4.fmu"))
    assert sum(1 for v in four.modelVariables if v.name.endswith("].frequency")) == 4
    f4 = _frequencies(arms / "KhorramiZhengArm4.fmu", 4)
    f2 = _frequencies(fmu_path("KhorramiZhengArm"), 2)
    assert np.allclose(f4[:2], f2, rtol=1e-12), (f4, f2)
    assert np.all(np.diff(f4) > 0)


def _frequencies(path, n):
    names = [f"link[2].mode[{j}].frequency" for j in range(1, n + 1)]
    r = simulate_fmu(str(path), stop_time=1e-3, output_interval=1e-3, output=names)
    return np.array([r[n][0] for n in names])


def test_the_three_link_arm_falls_loses_energy_and_stops_at_its_limits(arms):
    """Released from the horizontal under gravity: friction and the stops' restitution only
    take energy (kinetic plus potential never grows), the elbow meets its stop and stays within
    it, and Co-Simulation and Model Exchange agree."""
    out = ["joint[1].angle", "joint[2].angle", "joint[3].angle", "energy.kinetic", "energy.potential"]
    runs = {t: simulate_fmu(str(arms / "ThreeLinkArm.fmu"), fmi_type=t, stop_time=2.0, output_interval=1e-3,
                            relative_tolerance=1e-8, output=out)
            for t in ("CoSimulation", "ModelExchange")}
    for t, r in runs.items():
        e = r["energy.kinetic"] + r["energy.potential"]
        assert abs(e[0]) < 1e-12, t
        assert np.max(np.diff(e)) < 1e-9, t
        assert e[-1] < -1.0, t
        assert r["joint[1].angle"][200] < -0.1, t
        assert r["joint[2].angle"].min() >= -0.8 - 1e-9 and r["joint[2].angle"].max() <= 0.8 + 1e-9, t
        assert r["joint[2].angle"].min() < -0.8 + 1e-6, f"{t}: the elbow never reached its stop"
        assert np.all(np.abs(r["joint[3].angle"]) <= 1.5 + 1e-9), t
    cs, me = runs["CoSimulation"], runs["ModelExchange"]
    for n in out[:3]:
        assert np.max(np.abs(cs[n] - np.interp(cs["time"], me["time"], me[n]))) < 1e-4, n


def test_id_names_the_fmu(tmp_path):
    package(tmp_path, EXAMPLES / "ThreeLinkArm.json", "--id", "MyArm")
    for path, folder in ((tmp_path / "MyArm.fmu", "linux64"), (tmp_path / "fmi3" / "MyArm.fmu", "x86_64-linux")):
        assert validate_fmu(str(path)) == [], path
        assert read_model_description(str(path)).coSimulation.modelIdentifier == "MyArm"
        assert f"binaries/{folder}/MyArm.so" in zipfile.ZipFile(path).namelist()
    r = simulate_fmu(str(tmp_path / "MyArm.fmu"), stop_time=0.1, output=["joint[1].angle"])
    assert r["joint[1].angle"][-1] < 0


@pytest.mark.parametrize("change, says", [
    (('"length": 0.4', '"length": -0.4'), "link[1].length must be finite and > 0"),
    (('"restitution": 0.3', '"restitution": 1.3'), "joint[2].limit.restitution must be in [0, 1], got 1.3"),
    (('"dampingFactor": 0.01 }', '"dampingFator": 0.01 }'), "unknown field `dampingFator`"),
    (('"modelIdentifier": "ThreeLinkArm"', '"modelIdentifier": "Three Link"'), "not a C identifier"),
])
def test_bad_files_are_refused_before_anything_is_built(tmp_path, change, says):
    text = (EXAMPLES / "ThreeLinkArm.json").read_text()
    assert change[0] in text
    bad = tmp_path / "bad.json"
    bad.write_text(text.replace(change[0], change[1], 1))
    r = run([FLEXARM, "package", "--arm", bad, "--platforms", "linux64", "--out", tmp_path / "out"])
    assert r.returncode != 0
    assert says in r.stderr and str(bad) in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()


def test_a_missing_file_and_a_bad_id_say_so(tmp_path):
    r = run([FLEXARM, "package", "--arm", tmp_path / "none.json", "--out", tmp_path / "out"])
    assert r.returncode != 0 and "cannot read the arm configuration" in r.stderr, r.stderr
    r = run([FLEXARM, "package", "--arm", EXAMPLES / "ThreeLinkArm.json", "--id", "9lives",
             "--platforms", "linux64", "--out", tmp_path / "out"])
    assert r.returncode != 0 and "not a C identifier" in r.stderr, r.stderr
    r = run([FLEXARM, "package", "--id", "X"])
    assert r.returncode != 0 and "--arm" in r.stderr, r.stderr
