"""Exact directional derivatives, as FMPy's users meet them: every packaged FMU declares
providesDirectionalDerivative, and fmi2GetDirectionalDerivative of its outputs and state
derivatives with respect to its states and inputs equals central differences of the same FMU
(Model Exchange in continuous-time mode, Co-Simulation in initialization mode, where states
are start values, and after it for the inputs), at perturbed states; every dependency the
differences find is declared in ModelStructure."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ALL, fmu_path, model_exchange

RTOL = 1e-5


def knowns_and_unknowns(md):
    states = [d.variable.derivative for d in md.derivatives]
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    unknowns = [u.variable for u in md.outputs] + [d.variable for d in md.derivatives]
    return states, inputs, unknowns


def declared(md, initialization=False):
    """{unknown name: set of known names, or None when not declared}: ModelStructure's
    Outputs and Derivatives, or in initialization mode its InitialUnknowns (FMI 2.0, 2.2.8)."""
    out = {}
    listed = md.outputs + md.derivatives
    if initialization:
        listed = md.initialUnknowns + [u for u in listed if u.variable not in
                                       [i.variable for i in md.initialUnknowns]]
    for u in listed:
        deps = u.dependencies
        out.setdefault(u.variable.name, None if deps is None else {d.name for d in deps})
    return out


def perturbed(name, rng):
    """A value away from the start values, of the size the variable has in use."""
    if "mode" in name or name.startswith("tipVelocity"):
        return 0.01 * rng.uniform(-1, 1)
    return rng.uniform(-0.8, 0.8)


def compare(md, fmu, knowns, unknowns, set_known, label, initialization=False):
    """Forward columns against central differences; every difference found is declared."""
    deps = declared(md, initialization)
    uvr = [u.valueReference for u in unknowns]
    kvr = [k.valueReference for k in knowns]
    exact = np.zeros((len(unknowns), len(knowns)))
    central = np.zeros_like(exact)
    base = {k.valueReference: fmu.getReal([k.valueReference])[0] for k in knowns}
    for j, k in enumerate(knowns):
        seed = [0.0] * len(knowns)
        seed[j] = 1.0
        exact[:, j] = fmu.getDirectionalDerivative(uvr, kvr, seed)
        x = base[k.valueReference]
        h = 1e-6 * max(abs(x), 1e-2)
        set_known(k, x + h)
        plus = np.array(fmu.getReal(uvr))
        set_known(k, x - h)
        minus = np.array(fmu.getReal(uvr))
        set_known(k, x)
        central[:, j] = (plus - minus) / (2 * h)
    for i, u in enumerate(unknowns):
        row = max(np.abs(exact[i]).max(), np.abs(central[i]).max(), 1e-12)
        bad = np.abs(exact[i] - central[i]) > RTOL * row
        assert not bad.any(), (
            f"{label}: d {u.name} / d {[k.name for k, b in zip(knowns, bad) if b]}: "
            f"exact {exact[i][bad]} vs central {central[i][bad]}")
        found = {k.name for k, d in zip(knowns, central[i]) if abs(d) > 1e-8 * row}
        if deps.get(u.name) is not None:
            assert found <= deps[u.name], f"{label}: {u.name} depends on undeclared {found - deps[u.name]}"
    return exact


@pytest.mark.parametrize("name", ALL)
def test_model_exchange_derivatives_equal_central_differences(name):
    path = fmu_path(name)
    md = read_model_description(path)
    assert md.modelExchange.providesDirectionalDerivative
    assert md.coSimulation.providesDirectionalDerivative
    states, inputs, unknowns = knowns_and_unknowns(md)
    if not states and not inputs:
        pytest.skip(f"{name} has no knowns (its outputs depend on time only)")
    rng = np.random.default_rng(len(name))
    _, fmu, _ = model_exchange(name, instance="d")
    x = (ctypes.c_double * len(states))(*[perturbed(s.name, rng) for s in states])
    if states:
        fmu.setContinuousStates(x, len(x))
    for u in inputs:
        fmu.setReal([u.valueReference], [perturbed(u.name, rng)])
    order = [s.valueReference for s in states]

    def set_known(k, value):
        if k.valueReference in order:
            x[order.index(k.valueReference)] = value
            fmu.setContinuousStates(x, len(x))
        else:
            fmu.setReal([k.valueReference], [value])

    compare(md, fmu, states + inputs, unknowns, set_known, f"{name} ME")
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("name", ALL)
def test_co_simulation_derivatives_equal_central_differences(name):
    path = fmu_path(name)
    md = read_model_description(path)
    states, inputs, unknowns = knowns_and_unknowns(md)
    if not states and not inputs:
        pytest.skip(f"{name} has no knowns (its outputs depend on time only)")
    rng = np.random.default_rng(3 * len(name))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="d")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    for k in states + inputs:
        fmu.setReal([k.valueReference], [perturbed(k.name, rng)])
    fmu.enterInitializationMode()
    # In initialization mode the states are start values: knowns like the inputs.
    set_known = lambda k, value: fmu.setReal([k.valueReference], [value])  # noqa: E731
    compare(md, fmu, states + inputs, unknowns, set_known, f"{name} CS init", initialization=True)
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    if inputs:
        outputs = [u.variable for u in md.outputs]
        compare(md, fmu, inputs, outputs, set_known, f"{name} CS step")
    fmu.terminate()
    fmu.freeInstance()


def test_bad_derivative_calls_are_refused_with_a_message():
    md, fmu, byname = model_exchange("DeLucaSicilianoArm", instance="d")
    tip, angle, length = byname["link[2].tip.x"], byname["joint[1].angle"], byname["link[1].length"]
    # A parameter is not a known; an input is not an unknown; a NaN seed.
    for unknowns, knowns, seed in [([tip], [length], [1.0]),
                                   ([byname["joint[1].torque"]], [angle], [1.0]),
                                   ([tip], [angle], [float("nan")])]:
        with pytest.raises(Exception, match=r"status 3 \(error\)"):
            fmu.getDirectionalDerivative(unknowns, knowns, seed)
    # ... and the instance still answers a good call.
    assert np.isfinite(fmu.getDirectionalDerivative([tip], [angle], [1.0])[0])
    fmu.terminate()
    fmu.freeInstance()


def test_flexarm_linearize_writes_the_matrices_modes_and_a_bode_plot(tmp_path):
    """`flexarm linearize` as the README runs it: the JSON's A is the FMU's Jacobian as FMPy
    computes it by central differences (a second importer), its eigenvalues are A's, and the
    Bode plot of the torque-to-tip-deflection path is drawn."""
    import json
    import subprocess
    from conftest import ROOT

    flexarm = ROOT / "target" / "release" / "flexarm"
    path = fmu_path("DeLucaSicilianoArm")
    out = tmp_path / "lin.json"
    r = subprocess.run([flexarm, "linearize", path, "--set", "joint[1].angle=0.3", "--set",
                        "joint[2].angle=0.7", "-o", out], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "frequency [Hz]" in r.stdout and "damping" in r.stdout
    lin = json.loads(out.read_text())
    assert lin["jacobian"] == "directional derivatives"
    a = np.array(lin["A"])
    n = len(lin["states"])
    assert a.shape == (n, n) and np.array(lin["B"]).shape == (n, len(lin["inputs"]))
    ev = np.array([e["re"] + 1j * e["im"] for e in lin["eigenvalues"]])
    assert np.allclose(np.sort_complex(ev), np.sort_complex(np.linalg.eigvals(a)), rtol=1e-9, atol=1e-9)

    # FMPy, Model Exchange, central differences of fmi2GetDerivatives at the same point.
    _, fmu, _ = model_exchange("DeLucaSicilianoArm", instance="fd",
                               start={"joint[1].angle": 0.3, "joint[2].angle": 0.7})
    x = (ctypes.c_double * n)()
    fmu.getContinuousStates(x, n)
    x0 = np.array(x[:])
    dx = (ctypes.c_double * n)()
    fd = np.zeros((n, n))
    for j in range(n):
        h = 1e-6 * max(abs(x0[j]), 1e-2)
        cols = []
        for s in (h, -h):
            x[:] = list(x0 + s * (np.arange(n) == j))
            fmu.setContinuousStates(x, n)
            fmu.getDerivatives(dx, n)
            cols.append(np.array(dx[:]))
        fd[:, j] = (cols[0] - cols[1]) / (2 * h)
    fmu.terminate()
    fmu.freeInstance()
    assert np.abs(a - fd).max() <= 1e-5 * np.abs(a).max()

    png = tmp_path / "bode.png"
    r = subprocess.run([flexarm, "linearize", path, "--bode", "joint[1].torque:link[2].tip.deflection",
                        "-o", png], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # The same response as JSON: omega in rad/s and the frequency in Hz, as its units say;
    # the gain at the lowest frequency is C (jw - A)^-1 B + D from the matrices beside it.
    bode_json = tmp_path / "bode.json"
    r = subprocess.run([flexarm, "linearize", path, "--bode", "joint[1].torque:link[2].tip.deflection",
                        "-o", bode_json], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(bode_json.read_text())
    fr = doc["frequency_response"]
    assert "rad/s" in fr["units"] and "Hz" in fr["units"]
    assert np.allclose(np.array(fr["frequency_hz"]) * 2 * np.pi, fr["omega"], rtol=1e-15)
    A, B, C, D = (np.array(doc[k]) for k in "ABCD")
    i, o = doc["inputs"].index(fr["input"]), doc["outputs"].index(fr["output"])
    w = fr["omega"][0]
    g = (C @ np.linalg.solve(1j * w * np.eye(len(A)) - A, B) + D)[o, i]
    assert abs(complex(fr["re"][0], fr["im"][0]) - g) <= 1e-9 * abs(g)
    # A whole system, through its connections: the Khorrami loop with its outer loop is stable.
    sys_json = tmp_path / "sys.json"
    r = subprocess.run([flexarm, "linearize", ROOT / "scenarios" / "khorrami-fig4-outer.ssd",
                        "--outputs", "arm.link[2].tip.deflectionRate", "-o", sys_json],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lin = json.loads(sys_json.read_text())
    assert len(lin["states"]) == 8 and lin["states"][0] == "arm.joint[1].angle"
    assert max(e["re"] for e in lin["eigenvalues"]) < 0, "the closed loop is stable"
    # Bad requests: a clear error, exit 1.
    for args in (["--bode", "joint[1].torque:noSuch"], ["--set", "noSuch=1"], ["--inputs", "link[1].length"]):
        r = subprocess.run([flexarm, "linearize", path, *args, "-o", tmp_path / "x.json"],
                           capture_output=True, text=True)
        assert r.returncode == 1 and r.stderr.startswith("flexarm: error:"), (args, r.stderr)
