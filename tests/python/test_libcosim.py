"""Our self-contained SSP archives (target/ssp, written by `flexarm package`) in a third-party
master, libcosim (the OSP co-simulation library, through libcosimpy from PyPI): every scenario
runs as it is; an open loop agrees with our master; a closed loop differs from ours by exactly
libcosim's handling of direct feedthrough, which we reproduce step by step in FMPy."""

import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy.util import read_csv
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from conftest import ROOT, run
from slave import Slave

FLEXARM = ROOT / "target" / "release" / "flexarm"
SSP = ROOT / "target" / "ssp"
FMUS = ROOT / "target" / "fmus"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
STATES = ["joint[1].angle", "joint[2].angle", "joint[1].rate", "joint[2].rate"]

log_output_level(CosimLogLevel.ERROR)


def ssp_files():
    files = sorted(SSP.glob("*.ssp"))
    if not files:
        pytest.fail(f"no .ssp in {SSP}: run `flexarm package` first")
    return files


def step_of(ssp):
    """The step an .ssp asks for, where OMSimulator reads it (written by our exporter)."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    master = root.find(".//oms:FixedStepMaster", NS)
    assert master is not None, f"{ssp.name} has no fixed-step master annotation"
    return float(master.get("stepSize"))


class Cosim:
    """One libcosim execution of an .ssp, stepped by hand, reading the arm after each step."""

    def __init__(self, ssp, h):
        self.ns = round(h * 1e9)
        self.ex = CosimExecution.from_ssp_file(str(ssp), step_size=self.ns)
        self.obs = CosimObserver.create_last_value()
        assert self.ex.add_observer(self.obs)
        self.arm = self.ex.slave_index_from_instance_name("arm")
        self.vrs = {v.name.decode(): v.reference for v in self.ex.slave_variables(self.arm)}

    def run(self, steps, names, every=1):
        """`steps` steps, the arm's `names` read after every `every`-th."""
        rows = []
        refs = [self.vrs[n] for n in names]
        for k in range(steps):
            assert self.ex.step(), "libcosim step failed"
            if (k + 1) % every == 0:
                rows.append(self.obs.last_real_values(self.arm, refs))
        return np.array(rows)


@pytest.mark.parametrize("ssp", ssp_files(), ids=lambda p: p.stem)
def test_libcosim_runs_every_ssp_as_it_is(ssp):
    h = step_of(ssp)
    steps = max(1, round(0.1 / h))
    c = Cosim(ssp, h)
    rows = c.run(steps, STATES + ["link[2].tip.x"])
    assert np.all(np.isfinite(rows))
    assert abs(c.ex.status().current_time - steps * c.ns) == 0
    # Every scenario moves the arm (a reference trajectory drives it from t = 0).
    assert np.max(np.abs(rows[:, 3])) > 0.0


def bound_sets(ssp):
    """Each component's parameter set in an .ssp: {component: {name: (type, value)}}, read from
    the resources/<component>.ssv its SystemStructure.ssd binds by source."""
    ssv = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
    out = {}
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        for c in root.iter("{http://ssp-standard.org/SSP1/SystemStructureDescription}Component"):
            for b in c.iter("{http://ssp-standard.org/SSP1/SystemStructureDescription}ParameterBinding"):
                source = b.get("source")
                assert source == f"resources/{c.get('name')}.ssv", (ssp.name, source)
                assert not list(b), f"{ssp.name}: {c.get('name')} has inline values beside its .ssv"
                pset = ET.fromstring(z.read(source))
                out[c.get("name")] = {p.get("name"): (v.tag.removeprefix(ssv), v.get("value"))
                                      for p in pset.iter(f"{ssv}Parameter") for v in p}
    return out


@pytest.mark.parametrize("ssp", ssp_files(), ids=lambda p: p.stem)
def test_libcosim_applies_each_bundles_parameter_sets(ssp):
    """Every component's parameters travel as resources/<component>.ssv bound by source, and
    libcosim, reading the bundle as it is, starts each component with those values."""
    sets = bound_sets(ssp)
    assert sets, f"{ssp.name} binds no parameter set"
    c = Cosim(ssp, step_of(ssp))
    assert c.ex.step()
    for component, values in sets.items():
        index = c.ex.slave_index_from_instance_name(component)
        vrs = {v.name.decode(): v.reference for v in c.ex.slave_variables(index)}
        for name, (ty, text) in values.items():
            if ty == "Real":
                got, want = c.obs.last_real_values(index, [vrs[name]])[0], float(text)
            elif ty == "Integer":
                got, want = c.obs.last_integer_values(index, [vrs[name]])[0], int(text)
            else:
                got, want = bool(c.obs.last_boolean_values(index, [vrs[name]])[0]), text in ("true", "1")
            assert got == want, (ssp.name, component, name, got, want)


def write_ssp(path, ssd, fmus):
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        for f in fmus:
            z.write(FMUS / f"{f}.fmu", f"resources/{f}.fmu")


OPEN_LOOP = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="open_loop">
  <ssd:System name="open_loop">
    <ssd:Elements>
      <ssd:Component name="source" type="application/x-fmu-sharedlibrary" source="resources/JointTrajectory.fmu">
        <ssd:Connectors>
          <ssd:Connector name="joint[1].acceleration" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="joint[2].acceleration" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="joint[1].end"><ssv:Real value="0.5"/></ssv:Parameter>
            <ssv:Parameter name="joint[2].end"><ssv:Real value="-0.3"/></ssv:Parameter>
            <ssv:Parameter name="travelTime"><ssv:Real value="1.5"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="arm" type="application/x-fmu-sharedlibrary" source="resources/DeLucaSicilianoArm.fmu">
        <ssd:Connectors>
          <ssd:Connector name="joint[1].torque" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="joint[2].torque" kind="input"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="source" startConnector="joint[1].acceleration" endElement="arm" endConnector="joint[1].torque"/>
      <ssd:Connection startElement="source" startConnector="joint[2].acceleration" endElement="arm" endConnector="joint[2].torque"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"""


def our_master(ssp, tmp_path, stop, h, algorithm):
    out = tmp_path / f"{ssp.stem}-{algorithm}.csv"
    r = run([FLEXARM, "run", ssp, "-q", "-o", out, "--stop", stop, "--step", h,
             "--output-interval", h, "--algorithm", algorithm] + sum((["--output", f"arm.{n}"] for n in STATES), []))
    assert r.returncode == 0, r.stderr
    res = read_csv(out)
    return np.array([res[f"arm.{n}"] for n in STATES]).T[1:]  # rows after each step


def test_open_loop_agrees_with_our_master(tmp_path):
    """A signal source driving the arm: no feedthrough, so both masters feed the arm the
    source's value at the start of each step and must agree to rounding."""
    ssp = tmp_path / "open_loop.ssp"
    write_ssp(ssp, OPEN_LOOP, ["JointTrajectory", "DeLucaSicilianoArm"])
    h, stop = 1e-3, 2.0
    ours = our_master(ssp, tmp_path, stop, h, "jacobi")
    theirs = Cosim(ssp, h).run(round(stop / h), STATES)
    assert ours.shape == theirs.shape
    assert np.max(np.abs(ours[:, 1])) > 1e-2, "the arm moved"
    diff = np.max(np.abs(ours - theirs))
    print(f"open loop, libcosim vs flexarm (Jacobi): max |diff| = {diff:.2e}")
    assert diff <= 1e-9, diff


def lagged_twin(stop, h):
    """libcosim's fixed-step algorithm written out with FMPy for the Fig. 4 loop: all FMUs
    step from t_k, then every output is read and copied to the inputs it drives. A
    controller's torque, which depends directly on the arm's state, is thus the one it
    computed from the state of t_{k-1}: it lags one step behind ours (Jacobi with
    feedthrough propagated at t_k)."""
    arm = Slave("DeLucaSicilianoArm", instance="arm")
    ref = Slave("JointTrajectory", instance="reference",
                start={"joint[1].end": math.radians(45), "joint[2].end": math.radians(45), "travelTime": 8.0})
    ctrl = Slave("InversionFeedback", instance="controller")
    ctrl_in = set(ctrl.names(causality="input"))
    links = [(arm, n, ctrl, n) for n in arm.names(causality="output") if n in ctrl_in]
    links += [(ref, n, ctrl, n + "Ref") for n in ref.names(causality="output") if n + "Ref" in ctrl_in]
    links += [(ctrl, f"joint[{i}].torque", arm, f"joint[{i}].torque") for i in (1, 2)]

    def transfer():
        values = [src.get1(o) for src, o, _, _ in links]
        for (_, _, dst, i), v in zip(links, values):
            dst.set({i: v})

    # libcosim's initialisation sets inputs from outputs once per component (here after
    # initialisation, which gives the same values: the slaves' outputs do not change).
    for _ in range(3):
        transfer()
    rows = []
    for _ in range(round(stop / h)):
        for s in (arm, ref, ctrl):
            s.step(h)
        transfer()
        rows.append(arm.get(STATES))
    for s in (arm, ref, ctrl):
        s.close()
    return np.array(rows)


def test_closed_loop_differs_by_exactly_the_feedthrough_lag(tmp_path):
    ssp = SSP / "deluca-fig4.ssp"
    h, stop = 1e-3, 1.0
    theirs = Cosim(ssp, h).run(round(stop / h), STATES)
    twin = lagged_twin(stop, h)
    ours = our_master(ssp, tmp_path, stop, h, "jacobi")
    lag = np.max(np.abs(theirs - twin))
    ours_vs_theirs = np.max(np.abs(theirs - ours))
    print(f"Fig. 4 loop, 1 s: libcosim vs its algorithm in FMPy {lag:.2e}, vs flexarm {ours_vs_theirs:.2e}")
    assert lag <= 1e-9, lag
    # The lag is a real difference, not rounding: both are the same loop otherwise.
    assert ours_vs_theirs > 1e3 * max(lag, 1e-12)


def test_pd_loop_stays_calm_in_libcosim():
    """Issue 9: libcosim passes 1 ms as a difference of integer nanoseconds converted to
    seconds; when that cost the arm a second RK4 sub-step on half the steps, the De Luca PD
    loop started oscillating on joint 2 after about 5.5 s (rate +-6.8 rad/s). It must stay
    the calm rest-to-rest motion it is in our master."""
    ssp = SSP / "deluca-fig5.ssp"
    h = step_of(ssp)
    rows = Cosim(ssp, h).run(round(8.0 / h), STATES)
    rate2 = rows[:, 3]
    assert np.all(np.isfinite(rows))
    assert np.max(np.abs(rate2[round(5.0 / h):])) < 0.5, np.max(np.abs(rate2))
