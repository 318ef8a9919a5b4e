"""A thin convenience layer over fmpy's FMU2Slave and FMU3Slave, addressing variables by name:
what a user scripting a co-simulation in FMPy writes. `fmi=3` drives the FMI 3.0 archive of the
same FMU through FMPy's FMI 3.0 importer, with the same calls."""

import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import fmu_path


class Slave:
    def __init__(self, name, start=None, instance=None, start_time=0.0, fmi=2, path=None):
        path = path or fmu_path(name, fmi)
        self.fmi = fmi
        self.md = read_model_description(path)
        self.dir = extract(path, unzipdir=tempfile.mkdtemp())
        self.vars = {v.name: v for v in self.md.modelVariables}
        kind = FMU2Slave if fmi == 2 else FMU3Slave
        self.fmu = kind(guid=self.md.guid, unzipDirectory=self.dir,
                        modelIdentifier=self.md.coSimulation.modelIdentifier,
                        instanceName=instance or name)
        self.fmu.instantiate()
        if fmi == 2:
            self.fmu.setupExperiment(startTime=start_time)
            if start:
                self.set(start)
            self.fmu.enterInitializationMode()
        else:
            if start:
                self.set(start)
            self.fmu.enterInitializationMode(startTime=start_time)
        self.fmu.exitInitializationMode()
        self.time = start_time

    def set(self, values):
        reals = {k: v for k, v in values.items() if self.vars[k].type in ("Real", "Float64")}
        ints = {k: v for k, v in values.items() if self.vars[k].type in ("Integer", "Int32")}
        set_real, set_int = ((self.fmu.setReal, self.fmu.setInteger) if self.fmi == 2
                             else (self.fmu.setFloat64, self.fmu.setInt32))
        if reals:
            set_real([self.vars[k].valueReference for k in reals], [float(v) for v in reals.values()])
        if ints:
            set_int([self.vars[k].valueReference for k in ints], [int(v) for v in ints.values()])

    def get(self, names):
        vrs = [self.vars[n].valueReference for n in names]
        return self.fmu.getReal(vrs) if self.fmi == 2 else self.fmu.getFloat64(vrs)

    def get1(self, name):
        return self.get([name])[0]

    def step(self, h):
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def names(self, prefix="", suffix="", causality=None):
        return [n for n, v in self.vars.items() if n.startswith(prefix) and n.endswith(suffix)
                and (causality is None or v.causality == causality)]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
