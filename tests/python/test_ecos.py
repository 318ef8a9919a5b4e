"""Our self-contained SSP archives (target/ssp) in a third SSP master, Ecos (ecospy from PyPI,
C++; issue 40). Ecos applies ParameterBindings by set name, `init(parameter_set=NAME)`: every
set of a bundle is named after its scenario, so that one name applies them all. With it, every
bundle runs to its stop time, every component starts with its set's values, and Ecos is no
farther from our master than libcosim is (both step every FMU, then copy outputs to inputs:
a controller's torque lags one step behind ours; docs/master.md)."""

import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from ecospy import EcosLib
from ecospy.EcosSimulation import EcosSimulation

from conftest import ROOT, run
from test_libcosim import Cosim, bound_sets, ssp_files

FLEXARM = ROOT / "target" / "release" / "flexarm"
ANGLES = ["joint[1].angle", "joint[2].angle"]

EcosLib.set_log_level("warn")


def experiment(ssp):
    """(stop time, step, output interval) of a bundle, from its DefaultExperiment and our
    master's annotation."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    x = root.find("{http://ssp-standard.org/SSP1/SystemStructureDescription}DefaultExperiment")
    master = next(e for e in x.iter() if e.tag.endswith("}Master"))
    return float(x.get("stopTime")), float(master.get("stepSize")), float(master.get("outputInterval"))


class Ecos:
    """One Ecos simulation of a bundle, its parameter sets applied by the scenario's name."""

    def __init__(self, ssp, h):
        self.sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
        assert self.sim.init(parameter_set=ssp.stem), f"Ecos cannot initialise {ssp.name}: {EcosLib.get_last_error()}"

    def run(self, steps, every):
        rows = []
        for _ in range(steps // every):
            self.sim.step(every)
            rows.append([self.sim.get_time()] + [self.sim.get_real(f"arm::{n}") for n in ANGLES])
        return np.array(rows)

    def value(self, identifier, ty):
        return {"Real": self.sim.get_real, "Integer": self.sim.get_integer, "Boolean": self.sim.get_bool}[ty](identifier)

    def close(self):
        self.sim.terminate()
        self.sim.free()


def our_master(ssp, tmp_path):
    out = tmp_path / "ours.csv"
    r = run([FLEXARM, "run", ssp, "-q", "-o", out] + sum((["--output", f"arm.{n}"] for n in ANGLES), []))
    assert r.returncode == 0, r.stderr
    rows = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return {round(t, 9): v for t, *v in rows}


def farthest(rows, ours):
    """The largest joint-angle difference from our master at the rows' times."""
    return max(max(abs(a - b) for a, b in zip(v, ours[round(t, 9)])) for t, *v in rows)


@pytest.mark.parametrize("ssp", ssp_files(), ids=lambda p: p.stem)
def test_every_bundle_runs_in_ecos_with_its_sets_and_agrees_as_libcosim_does(ssp, tmp_path):
    stop, h, dt = experiment(ssp)
    steps, every = round(stop / h), round(dt / h)
    ecos = Ecos(ssp, h)
    try:
        # One set name applied every component's set (a default init applies none).
        for component, values in bound_sets(ssp).items():
            for name, (ty, text) in values.items():
                want = {"Real": float, "Integer": int}.get(ty, lambda t: t in ("true", "1"))(text)
                assert ecos.value(f"{component}::{name}", ty) == want, (component, name)
        theirs = ecos.run(steps, every)
    finally:
        ecos.close()
    assert theirs[-1, 0] == pytest.approx(stop, abs=1e-9)
    ours = our_master(ssp, tmp_path)
    cosim = Cosim(ssp, h).run(steps, ANGLES, every)
    times = [(k + 1) * every * h for k in range(len(cosim))]
    libcosim = np.column_stack([times, cosim])
    d_ecos, d_libcosim = farthest(theirs, ours), farthest(libcosim, ours)
    between = farthest(theirs, {round(t, 9): v for t, *v in libcosim})
    print(f"{ssp.stem}: max |joint angle - ours|: Ecos {d_ecos:.3g} rad, libcosim {d_libcosim:.3g} rad; "
          f"Ecos - libcosim {between:.3g} rad")
    assert d_ecos <= 1.5 * d_libcosim + 1e-6
