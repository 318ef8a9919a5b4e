"""The FMI 3.0 archives (target/fmus/fmi3/) in FMPy's FMI 3.0 importer: schema validation, both
interfaces, the same variable table as the FMI 2.0 archives, the same numbers on an open loop
and on the De Luca Eq. 41 loop, and the FMI 3.0-specific calls."""

import ctypes

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import ALL, PLANTS, fmi3_counts, fmu_path, model_exchange
from test_closed_loop import run_deluca_inversion


@pytest.mark.parametrize("name", ALL)
def test_validates_with_fmpys_fmi3_schema(name):
    path = fmu_path(name, 3)
    assert validate_fmu(str(path)) == []
    md = read_model_description(path)
    assert md.fmiVersion == "3.0"
    assert md.coSimulation is not None and md.modelExchange is not None
    assert md.instantiationToken == read_model_description(fmu_path(name)).guid


@pytest.mark.parametrize("name", ALL)
def test_the_variable_table_is_the_fmi2_one(name):
    """Names, value references, causality, variability, units and start values: scripts work
    unchanged across versions. FMI 3.0 adds `time`, the independent variable, after them."""
    v2 = {v.name: v for v in read_model_description(fmu_path(name)).modelVariables}
    v3 = {v.name: v for v in read_model_description(fmu_path(name, 3)).modelVariables}
    assert v3.pop("time").causality == "independent"
    assert v3.keys() == v2.keys()
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for n, a in v2.items():
        b = v3[n]
        assert (b.valueReference, b.causality, b.variability, b.initial, b.unit, b.start) == \
            (a.valueReference, a.causality, a.variability, a.initial, a.unit, a.start), n
        assert b.type == types[a.type], n


def torque_input(stop):
    u = np.zeros(3, dtype=[("time", float), ("joint[1].torque", float), ("joint[2].torque", float)])
    u["time"] = [0.0, stop / 2, stop]
    u["joint[1].torque"] = [0.02, -0.01, 0.0]
    u["joint[2].torque"] = [-0.004, 0.003, 0.0]
    return u


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("name", ALL)
def test_simulates_as_the_fmi2_fmu_does(name, fmi_type):
    """`simulate_fmu` on both archives: every output, every 10 ms for 2 s (the plants driven by
    torques that change mid-run), equal to 1e-12."""
    stop = 2.0
    kw = dict(fmi_type=fmi_type, stop_time=stop, output_interval=0.01)
    if name in PLANTS:
        kw["input"] = torque_input(stop)
    r2 = simulate_fmu(fmu_path(name), **kw)
    r3 = simulate_fmu(fmu_path(name, 3), **kw)
    assert r2.dtype.names == r3.dtype.names and len(r2) == len(r3) == 201
    diff = max(np.max(np.abs(r2[c] - r3[c])) for c in r2.dtype.names)
    if name in PLANTS:
        assert np.max(np.abs(r3["joint[1].angle"])) > 1e-3, "the torques moved the arm"
    assert diff <= 1e-12, diff


def test_the_de_luca_eq_41_loop_equals_the_fmi2_loop():
    """Trajectory, inversion feedback and arm scripted in FMPy at 1 ms, once with the FMI 2.0
    archives and once with the FMI 3.0 ones: the same numbers."""
    r2 = run_deluca_inversion(stop=3.0, fmi=2)
    r3 = run_deluca_inversion(stop=3.0, fmi=3)
    assert r2.shape == r3.shape
    assert np.max(np.abs(r2[:, 5:])) > 1e-3, "the loop applied torques"
    assert np.max(np.abs(r2 - r3)) <= 1e-12


class Messages:
    """An FMI 3.0 logger that keeps the messages."""

    def __init__(self):
        self.lines = []

    def __call__(self, env, status, category, message):
        self.lines.append((status, message.decode()))


def slave(name, **kw):
    path = fmu_path(name, 3)
    md = read_model_description(path)
    log = Messages()
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="i")
    fmu.instantiate(logMessage=log, **kw)
    return md, fmu, log


def test_fmi3_calls_time_state_and_refusals():
    md, fmu, log = slave("KhorramiZhengArm")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.enterInitializationMode(startTime=0.5, stopTime=1.0)
    fmu.setFloat64([vr["joint[1].torque"]], [0.03])
    fmu.exitInitializationMode()
    # the independent variable reads as the time, and cannot be set
    assert fmu.getFloat64([vr["time"]]) == [0.5]
    with pytest.raises(Exception):
        fmu.setFloat64([vr["time"]], [2.0])
    assert "independent variable" in log.lines[-1][1]
    # doStep reports the time it reached and no event, early return or termination
    event, terminate, early, last = (ctypes.c_bool(True), ctypes.c_bool(True), ctypes.c_bool(True),
                                     ctypes.c_double(0.0))
    status = fmu.fmi3DoStep(fmu.component, 0.5, 0.25, False, ctypes.byref(event), ctypes.byref(terminate),
                            ctypes.byref(early), ctypes.byref(last))
    assert status == 0 and last.value == 0.75 and not (event.value or terminate.value or early.value)
    # FMU state: serialize, step on, restore: the same values again
    state = fmu.getFMUState()
    data = fmu.serializeFMUState(state)
    before = fmu.getFloat64([vr["joint[1].angle"], vr["link[2].tip.y"]])
    fmu.doStep(0.75, 0.25)
    assert fmu.getFloat64([vr["joint[1].angle"]]) != before[:1]
    fmu.setFMUState(fmu.deserializeFMUState(data))
    assert fmu.getFloat64([vr["joint[1].angle"], vr["link[2].tip.y"]]) == before
    # past the stop time of fmi3EnterInitializationMode
    with pytest.raises(Exception):
        fmu.doStep(0.75, 0.5)
    assert "past the stop time" in log.lines[-1][1]
    # no event mode in Co-Simulation: refused, saying so
    with pytest.raises(Exception):
        fmu.enterEventMode()
    assert "no event mode" in log.lines[-1][1]
    # arrays, other types, clocks: refused with a message
    with pytest.raises(Exception):
        fmu.getInt8([vr["joint[1].angle"]])
    assert "is Float64, not Int8" in log.lines[-1][1]
    fmu.freeFMUState(state)
    fmu.terminate()
    fmu.freeInstance()


def test_event_mode_is_refused_in_co_simulation():
    with pytest.raises(Exception):
        slave("JointPD", eventModeUsed=True)


@pytest.mark.parametrize("stops", [False, True])
@pytest.mark.parametrize("name", ALL)
def test_count_functions_equal_the_xml(name, stops):
    """fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators answer what the
    modelDescription declares, in initialisation and continuous-time mode, for every FMU; the
    arms with their end stops off (the default) and on (the indicators are declared either
    way: two per joint)."""
    md = read_model_description(fmu_path(name, 3))
    names = {v.name for v in md.modelVariables}
    booleans = {f"joint[{i}].limit.enabled": True for i in (1, 2)} if stops else None
    if stops and not booleans.keys() <= names:
        pytest.skip("no end stops")
    early, late, xml = fmi3_counts(fmu_path(name, 3), booleans)
    assert early == late == xml, (early, late, xml)
    if name in PLANTS:
        assert xml == (len(md.derivatives), 4) and xml[0] > 0


@pytest.mark.parametrize("name", PLANTS)
def test_model_exchange_counts_and_derivatives(name):
    """fmi3GetNumberOfContinuousStates equals the XML's state count, and the ME derivatives
    equal the FMI 2.0 archive's at the same state."""
    md, fmu, _ = model_exchange(name, fmi=3)
    n = fmu.getNumberOfContinuousStates()
    assert n == len(md.derivatives) > 0
    x = np.linspace(-0.1, 0.1, n)
    xs = (ctypes.c_double * n)(*x)
    fmu.setContinuousStates(xs, n)
    dx = (ctypes.c_double * n)()
    fmu.getContinuousStateDerivatives(dx, n)
    dx3 = np.array(dx)
    fmu.terminate()
    fmu.freeInstance()

    _, me2, _ = model_exchange(name, instance="me2")
    me2.setContinuousStates(xs, n)
    dx2 = (ctypes.c_double * n)()
    me2.getDerivatives(dx2, n)
    me2.terminate()
    me2.freeInstance()
    assert np.all(np.isfinite(dx3)) and np.max(np.abs(dx3)) > 0
    assert np.array_equal(dx3, np.array(dx2))
