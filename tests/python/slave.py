"""A thin convenience layer over fmpy's FMU2Slave, addressing variables by name: what a user
scripting a co-simulation in FMPy writes."""

import tempfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import fmu_path


class Slave:
    def __init__(self, name, start=None, instance=None, start_time=0.0):
        path = fmu_path(name)
        self.md = read_model_description(path)
        self.dir = extract(path, unzipdir=tempfile.mkdtemp())
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=instance or name)
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=start_time)
        if start:
            self.set(start)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time = start_time

    def set(self, values):
        reals = {k: v for k, v in values.items() if self.vars[k].type == "Real"}
        ints = {k: v for k, v in values.items() if self.vars[k].type == "Integer"}
        if reals:
            self.fmu.setReal([self.vars[k].valueReference for k in reals], [float(v) for v in reals.values()])
        if ints:
            self.fmu.setInteger([self.vars[k].valueReference for k in ints], [int(v) for v in ints.values()])

    def get(self, names):
        return self.fmu.getReal([self.vars[n].valueReference for n in names])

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
