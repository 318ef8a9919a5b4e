"""The flexarm master (`flexarm run`) as users run it: paper scenarios against the same loop
scripted in FMPy, a third-party FMU (a minimal FMU written in C here), .ssp archives, and
clear errors for bad systems and options."""

import math
import zipfile

import numpy as np
import pytest
from fmpy.util import read_csv

from conftest import ROOT, c_fmu, run
from slave import Slave

FLEXARM = ROOT / "target" / "release" / "flexarm"
SCENARIOS = ROOT / "scenarios"
FMUS = ROOT / "target" / "fmus"


def flexarm_run(system, tmp_path, *args):
    out = tmp_path / "out.csv"
    r = run([FLEXARM, "run", system, "-q", "-o", out, *args])
    return r, out


def twin(algorithm, controller_name, controller_params, stop, h=1e-3, every=10):
    """The master's loop (master/src/system.rs) written again with FMPy."""
    arm = Slave("DeLucaSicilianoArm", instance="arm")
    ref = Slave("JointTrajectory", instance="reference",
                start={"joint[1].end": math.radians(45), "joint[2].end": math.radians(45), "travelTime": 8.0})
    ctrl = Slave(controller_name, instance="controller", start=controller_params)
    ctrl_inputs = set(ctrl.names(causality="input"))
    arm_to_ctrl = [n for n in arm.names(causality="output") if n in ctrl_inputs]
    ref_to_ctrl = [(n, n + "Ref") for n in ref.names(causality="output") if n + "Ref" in ctrl_inputs]
    torques = ["joint[1].torque", "joint[2].torque"]
    cache = {}

    def read(s, names, key):
        cache[key] = s.get(names)

    def feed_ctrl():
        ctrl.set(dict(zip(arm_to_ctrl, cache["arm"])) | dict(zip([b for _, b in ref_to_ctrl], cache["ref"])))

    def propagate():  # order: arm, reference, controller
        arm.set(dict(zip(torques, cache.get("ctrl", [0.0, 0.0]))))
        read(arm, arm_to_ctrl, "arm")
        read(ref, [a for a, _ in ref_to_ctrl], "ref")
        feed_ctrl()
        read(ctrl, torques, "ctrl")

    propagate()
    propagate()
    rows = [[0.0] + arm.get(["joint[1].angle", "joint[2].angle", "link[2].mode[1].q"])]
    for k in range(int(round(stop / h))):
        if algorithm == "jacobi":
            propagate()
            arm.set(dict(zip(torques, cache["ctrl"])))
            feed_ctrl()
            for s in (arm, ref, ctrl):
                s.step(h)
        else:
            arm.set(dict(zip(torques, cache["ctrl"])))
            arm.step(h)
            read(arm, arm_to_ctrl, "arm")
            ref.step(h)
            read(ref, [a for a, _ in ref_to_ctrl], "ref")
            feed_ctrl()
            ctrl.step(h)
            read(ctrl, torques, "ctrl")
        if (k + 1) % every == 0:
            propagate()
            rows.append([(k + 1) * h] + arm.get(["joint[1].angle", "joint[2].angle", "link[2].mode[1].q"]))
    for s in (arm, ref, ctrl):
        s.close()
    return np.array(rows)


@pytest.mark.parametrize("scenario,algorithm,controller,params", [
    ("deluca-fig4", "jacobi", "InversionFeedback", {}),
    ("deluca-fig5", "gauss-seidel", "JointPD",
     {"joint[1].kp": 1.0, "joint[2].kp": 0.04, "joint[1].kd": 2.0, "joint[2].kd": 0.4}),
])
def test_master_agrees_with_the_same_loop_in_fmpy(tmp_path, scenario, algorithm, controller, params):
    stop = 4.0
    r, out = flexarm_run(SCENARIOS / f"{scenario}.ssd", tmp_path, "--stop", stop, "--algorithm", algorithm,
                         "--output-interval", 0.01)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    ours = np.column_stack([res["time"], res["arm.joint[1].angle"], res["arm.joint[2].angle"],
                            res["arm.link[2].mode[1].q"]])
    theirs = twin(algorithm, controller, params, stop)
    assert ours.shape == theirs.shape
    assert np.max(np.abs(ours[:, 1]) > 0.1), "the arm moved"
    diff = np.max(np.abs(ours - theirs))
    print(f"{scenario} ({algorithm}): max |master - fmpy| = {diff:.2e}")
    assert diff < 1e-12


@pytest.fixture(scope="module")
def integrator(tmp_path_factory):
    """The hand-written C FMU, compiled and laid out as an unpacked FMU folder."""
    return c_fmu(tmp_path_factory.mktemp("fmu"), "Integrator")


def ssd(tmp_path, components, connections, stop=8.0, step=1e-3):
    comps = "".join(
        f'<ssd:Component name="{n}" type="application/x-fmu-sharedlibrary" source="{src}">{params}</ssd:Component>'
        for n, src, params in components)
    conns = "".join(f'<ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}"/>'
                    for a, b, c, d in connections)
    text = f"""<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="t">
  <ssd:System name="t"><ssd:Elements>{comps}</ssd:Elements><ssd:Connections>{conns}</ssd:Connections></ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}">
    <ssd:Annotations><ssc:Annotation type="org.flexarm.master"><m:Master xmlns:m="urn:flexarm:master" stepSize="{step}"/></ssc:Annotation></ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>"""
    path = tmp_path / "system.ssd"
    path.write_text(text)
    return path


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_master_runs_a_third_party_fmu(tmp_path, integrator, algorithm):
    """Our trajectory's joint rate integrated by the C FMU must give back the joint angle,
    with the input the algorithm promises: Jacobi holds u(t_k) over [t_k, t_k+1]; Gauss-Seidel
    steps the trajectory first, so the integrator sees u(t_k+1). The C FMU's feedthrough output
    must equal its input at every row."""
    system = ssd(tmp_path, [("ref", FMUS / "JointTrajectory.fmu", ""), ("integ", integrator, "")],
                 [("ref", "joint[1].rate", "integ", "u")])
    r, out = flexarm_run(system, tmp_path, "--output-interval", 0.001, "--algorithm", algorithm)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    rate = res["ref.joint[1].rate"]
    held = rate[:-1] if algorithm == "jacobi" else rate[1:]
    expected = np.concatenate([[0.0], np.cumsum(held) * 1e-3])
    assert np.max(np.abs(res["integ.y"] - expected)) < 1e-12
    assert np.max(np.abs(res["integ.z"] - rate)) < 1e-15
    assert abs(res["integ.y"][-1] - math.radians(45)) < 1e-6


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_integer_and_boolean_connections(tmp_path, integrator, algorithm):
    """Integer and Boolean values cross a connection unchanged (the master keeps every value
    as a double in its link buffers): i1's step count and sign flag drive i2's inputs, which
    i2 echoes as direct-feedthrough outputs, so at every recorded row (taken after the inputs
    are propagated) the echoes equal their sources whatever the algorithm."""
    system = ssd(tmp_path, [("ref", FMUS / "JointTrajectory.fmu", ""), ("i1", integrator, ""),
                            ("i2", integrator, "")],
                 [("ref", "joint[1].rate", "i1", "u"), ("i1", "steps", "i2", "nIn"),
                  ("i1", "positive", "i2", "bIn")], stop=1.0)
    r, out = flexarm_run(system, tmp_path, "--output-interval", 0.001, "--algorithm", algorithm)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    assert list(res["i1.steps"][:3]) == [0, 1, 2] and res["i1.steps"][-1] == 1000
    assert np.array_equal(res["i2.nEcho"], res["i1.steps"])
    assert np.array_equal(res["i2.bEcho"], res["i1.positive"])
    assert res["i1.positive"][0] == 0 and res["i1.positive"][-1] == 1
    # Recording is by value type too, and a String cannot be a column.
    err = failing(tmp_path, system, "--output", "i1.label")
    assert "a String variable cannot be recorded" in err, err


def test_an_ssp_archive_runs_like_its_ssd(tmp_path):
    archive = tmp_path / "fig4.ssp"
    text = (SCENARIOS / "deluca-fig4.ssd").read_text().replace("../target/fmus/", "resources/")
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("SystemStructure.ssd", text)
        for f in ["DeLucaSicilianoArm", "JointTrajectory", "InversionFeedback"]:
            z.write(FMUS / f"{f}.fmu", f"resources/{f}.fmu")
    r1, out1 = flexarm_run(archive, tmp_path, "--stop", 1.0)
    assert r1.returncode == 0, r1.stderr
    (tmp_path / "b").mkdir()
    r2, out2 = flexarm_run(SCENARIOS / "deluca-fig4.ssd", tmp_path / "b", "--stop", 1.0)
    assert r2.returncode == 0, r2.stderr
    assert out1.read_text() == out2.read_text()


def failing(tmp_path, system, *args):
    r, _ = flexarm_run(system, tmp_path, *args)
    assert r.returncode != 0
    return r.stderr


def test_clear_errors_for_bad_systems(tmp_path, integrator):
    traj = FMUS / "JointTrajectory.fmu"
    cases = [
        ([("a", tmp_path / "missing.fmu", "")], [], "does not exist"),
        ([("a", traj, ""), ("b", integrator, "")], [("a", "joint[1].nothing", "b", "u")], "has no variable 'joint[1].nothing'"),
        ([("a", traj, ""), ("b", integrator, "")], [("a", "profile", "b", "u")], "type mismatch"),
        ([("a", traj, ""), ("b", integrator, "")], [("b", "u", "b", "u")], "not an output"),
        ([("a", traj, ""), ("b", integrator, "")], [("a", "joint[1].rate", "b", "y")], "not an input"),
        ([("a", traj, ""), ("b", integrator, "")], [("a", "joint[1].rate", "c", "u")], "no component 'c'"),
        ([("i1", integrator, ""), ("i2", integrator, "")], [("i1", "z", "i2", "u"), ("i2", "z", "i1", "u")], "algebraic loop"),
    ]
    for components, connections, message in cases:
        system = ssd(tmp_path, components, connections)
        err = failing(tmp_path, system)
        assert message in err, err


def test_an_fmu_error_is_reported_with_the_fmu_log(tmp_path):
    # Each value is inside its declared range; together the link's mass overflows.
    huge = "1.7976931348623157e308"
    err = failing(tmp_path, SCENARIOS / "deluca-fig4.ssd", "--set", f"arm.link[2].length={huge}",
                  "--set", f"arm.link[2].massPerLength={huge}", "--stop", "1")
    assert "during initialisation" in err and "of arm returned fmi2Error" in err, err
    assert "link[2].mass (massPerLength * length) must be finite and > 0" in err, err
    # A value outside the declared range is refused by the set itself, with the range.
    err = failing(tmp_path, SCENARIOS / "deluca-fig4.ssd", "--set", "arm.link[2].EI=0", "--stop", "1")
    assert "fmi2SetReal of arm returned fmi2Error" in err and "outside [" in err, err


def test_clear_errors_for_bad_options_and_files(tmp_path):
    fig4 = SCENARIOS / "deluca-fig4.ssd"
    assert "invalid experiment" in failing(tmp_path, fig4, "--step", "0")
    assert "not a multiple" in failing(tmp_path, fig4, "--stop", "1", "--output-interval", "0.0015")
    assert "unknown algorithm" in failing(tmp_path, fig4, "--algorithm", "newton")
    assert "no component 'nobody'" in failing(tmp_path, fig4, "--set", "nobody.x=1")
    bad = tmp_path / "bad.ssd"
    bad.write_text("<ssd:SystemStructureDescription")
    assert "not well-formed" in failing(tmp_path, bad)
    assert "cannot read" in failing(tmp_path, tmp_path / "absent.ssd")


@pytest.fixture(scope="module")
def spring3(tmp_path_factory):
    """The hand-written FMI 3.0 C FMU (tests/c/Spring3), compiled into an unpacked FMU folder."""
    return c_fmu(tmp_path_factory.mktemp("fmu3"), "Spring3", version=3)


@pytest.mark.parametrize("arm_version", [2, 3])
def test_a_third_party_fmi3_fmu_drives_our_arm(tmp_path, spring3, arm_version):
    """A mixed system: the C FMU (FMI 3.0, direct feedthrough torque = -k angle - d rate)
    closes joint 1 of the De Luca arm (its FMI 2.0 archive, and its FMI 3.0 one). At every row
    the recorded torque is the spring's law of the recorded joint state (the feedthrough is
    ordered after the arm), and the arm released from 0.3 rad swings back towards 0."""
    arm = FMUS / "DeLucaSicilianoArm.fmu" if arm_version == 2 else FMUS / "fmi3" / "DeLucaSicilianoArm.fmu"
    params = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
              '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
              'version="1.0" name="p"><ssv:Parameters>'
              '<ssv:Parameter name="joint[1].angle"><ssv:Real value="0.3"/></ssv:Parameter>'
              '</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>'
              '</ssd:ParameterBindings>')
    system = ssd(tmp_path, [("arm", arm, params), ("spring", spring3, "")],
                 [("arm", "joint[1].angle", "spring", "angle"), ("arm", "joint[1].rate", "spring", "rate"),
                  ("spring", "torque", "arm", "joint[1].torque")], stop=6.0)
    r, out = flexarm_run(system, tmp_path, "--output-interval", 0.01)
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    theta, omega, tau = res["arm.joint[1].angle"], res["arm.joint[1].rate"], res["spring.torque"]
    assert theta[0] == 0.3
    assert np.max(np.abs(tau - (-0.2 * theta - 0.05 * omega))) < 1e-15
    assert np.min(theta) < 0.0 < np.max(theta), "the spring swings the arm through 0"
    assert np.max(np.abs(theta[-100:])) < 0.3


def test_the_fmi3_scenarios_run_as_the_fmi2_ones(tmp_path):
    """Every FMU of the De Luca Fig. 4 loop from its FMI 3.0 archive: the same CSV, in both
    couplings."""
    text = (SCENARIOS / "deluca-fig4.ssd").read_text().replace("../target/fmus/", "../target/fmus/fmi3/")
    assert text.count("fmus/fmi3/") == 3
    mixed = SCENARIOS / ".test-fig4-fmi3.ssd"
    mixed.write_text(text)
    try:
        for coupling in (["--coupling", "co-simulation"], ["--coupling", "continuous", "--tolerance", "1e-8"]):
            (tmp_path / "a").mkdir(exist_ok=True)
            (tmp_path / "b").mkdir(exist_ok=True)
            r3, out3 = flexarm_run(mixed, tmp_path / "a", "--stop", 2.0, *coupling)
            assert r3.returncode == 0, r3.stderr
            r2, out2 = flexarm_run(SCENARIOS / "deluca-fig4.ssd", tmp_path / "b", "--stop", 2.0, *coupling)
            assert r2.returncode == 0, r2.stderr
            assert out3.read_text() == out2.read_text(), coupling
    finally:
        mixed.unlink()
