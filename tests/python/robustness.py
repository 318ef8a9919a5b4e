"""Black-box robustness suite: drives one packaged FMU over its raw C ABI (ctypes) through
every case below, each case in a forked child process so that a crash (signal) or a hang
(timeout) is recorded instead of taking the suite down.

    python robustness.py FMU [--json]

Prints one JSON report: per case its outcome (`ok`, `failed: why`, `crash: signal`, `hang`),
how many FMI calls returned fmi2Error, and a summary. Expectations follow the FMI 2.0
standard: a wrong call returns fmi2Error (or fmi2Discard where the standard says), logs a
message through the logger callback with "%s" as format, leaves the process alive and, where
the standard allows, the instance usable.
"""

import ctypes as C
import json
import math
import os
import random
import select
import shutil
import signal
import sys
import tempfile
import struct
import xml.etree.ElementTree as ET

from fmpy import extract
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE, fmi2StepFinishedTYPE

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
TIMEOUT = 20.0
LOG = []
CALLS = {"error": 0}

# ctypes cannot declare variadic callbacks; on x86-64 System V the first variadic argument is
# passed like a sixth fixed one, so the logger is declared with the message text as that.
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)


@LOGGER
def logger(env, name, status, category, fmt, text):
    LOG.append({"status": status, "format": (fmt or b"").decode(errors="replace"),
                "text": (text or b"").decode(errors="replace")})


class Fmu:
    """One unpacked FMU, its library and its variables by role."""

    def __init__(self, path, unpacked=None):
        self.path = path
        self.dir = unpacked or str(extract(path, unzipdir=tempfile.mkdtemp()))
        root = ET.parse(f"{self.dir}/modelDescription.xml").getroot()
        self.guid = root.get("guid")
        self.ident = root.find("CoSimulation").get("modelIdentifier")
        self.vars = []
        for sv in root.iter("ScalarVariable"):
            self.vars.append({"name": sv.get("name"), "vr": int(sv.get("valueReference")), "type": sv[0].tag,
                              "causality": sv.get("causality"), "variability": sv.get("variability"),
                              "initial": sv.get("initial"), "start": sv[0].get("start"),
                              "min": sv[0].get("min"), "max": sv[0].get("max")})
        self.lib = C.CDLL(f"{self.dir}/binaries/linux64/{self.ident}.so")
        self.resources = "file://" + self.dir + "/resources"
        L = self.lib
        L.fmi2Instantiate.restype = C.c_void_p
        L.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_void_p, C.c_int, C.c_int]
        for f in ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
                  "fmi2CancelStep", "fmi2EnterEventMode", "fmi2EnterContinuousTimeMode"]:
            getattr(L, f).argtypes = [C.c_void_p]
        L.fmi2FreeInstance.argtypes = [C.c_void_p]
        L.fmi2FreeInstance.restype = None
        L.fmi2SetupExperiment.argtypes = [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]
        L.fmi2DoStep.argtypes = [C.c_void_p, C.c_double, C.c_double, C.c_int]
        for f, t in [("Real", C.c_double), ("Integer", C.c_int), ("Boolean", C.c_int)]:
            getattr(L, f"fmi2Get{f}").argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(t)]
            getattr(L, f"fmi2Set{f}").argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(t)]
        L.fmi2GetString.argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_char_p)]
        L.fmi2SetDebugLogging.argtypes = [C.c_void_p, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]
        L.fmi2GetFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        L.fmi2SetFMUstate.argtypes = [C.c_void_p, C.c_void_p]
        L.fmi2FreeFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        L.fmi2SerializedFMUstateSize.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]
        L.fmi2SerializeFMUstate.argtypes = [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]
        L.fmi2DeSerializeFMUstate.argtypes = [C.c_void_p, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]
        L.fmi2GetRealStatus.argtypes = [C.c_void_p, C.c_int, C.POINTER(C.c_double)]
        L.fmi2GetDirectionalDerivative.argtypes = [C.c_void_p, C.c_void_p, C.c_size_t, C.c_void_p, C.c_size_t, C.c_void_p, C.c_void_p]
        L.fmi2GetVersion.restype = C.c_char_p
        L.fmi2SetTime.argtypes = [C.c_void_p, C.c_double]
        for fn in ["fmi2SetContinuousStates"]:
            getattr(L, fn).argtypes = [C.c_void_p, C.POINTER(C.c_double), C.c_size_t]
        for fn in ["fmi2GetContinuousStates", "fmi2GetDerivatives", "fmi2GetNominalsOfContinuousStates",
                   "fmi2GetEventIndicators"]:
            getattr(L, fn).argtypes = [C.c_void_p, C.POINTER(C.c_double), C.c_size_t]
        L.fmi2NewDiscreteStates.argtypes = [C.c_void_p, C.c_void_p]
        L.fmi2CompletedIntegratorStep.argtypes = [C.c_void_p, C.c_int, C.POINTER(C.c_int), C.POINTER(C.c_int)]
        self.nx = sum(1 for sv in root.iter("ScalarVariable") if sv[0].get("derivative") is not None)
        self.nz = int(root.get("numberOfEventIndicators", "0"))
        self.derivatives = root.find("CoSimulation").get("providesDirectionalDerivative") == "true"
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = C.cast(logger, fmi2CallbackLoggerTYPE)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(0)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(0)
        self.callbacks.stepFinished = fmi2StepFinishedTYPE(0)
        self.callbacks.componentEnvironment = None

    # --- variables by role ---
    def pick(self, **want):
        for v in self.vars:
            if all(v.get(k) == x for k, x in want.items()):
                return v
        return None

    def reals(self, **want):
        return [v for v in self.vars if v["type"] == "Real" and all(v.get(k) == x for k, x in want.items())]

    # --- calls ---
    def call(self, name, *args):
        s = getattr(self.lib, name)(*args)
        if s == ERROR:
            CALLS["error"] += 1
        return s

    def instantiate(self, name=b"inst", fmu_type=1, guid=None, resources=None, callbacks=True):
        cb = C.byref(self.callbacks) if callbacks else None
        guid = self.guid.encode() if guid is None else guid
        res = self.resources.encode() if resources is None else resources
        return self.lib.fmi2Instantiate(name, fmu_type, guid, res, cb, 0, 0)

    def set_real(self, c, vrs, values):
        return self.call("fmi2SetReal", c, (C.c_uint * len(vrs))(*vrs), len(vrs), (C.c_double * len(vrs))(*values))

    def get_real(self, c, vrs):
        out = (C.c_double * len(vrs))()
        s = self.call("fmi2GetReal", c, (C.c_uint * len(vrs))(*vrs), len(vrs), out)
        return s, list(out)

    def set_integer(self, c, vrs, values):
        return self.call("fmi2SetInteger", c, (C.c_uint * len(vrs))(*vrs), len(vrs), (C.c_int * len(vrs))(*values))

    def ready(self):
        c = self.instantiate()
        assert c, "instantiate failed"
        assert self.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0) == OK
        assert self.call("fmi2EnterInitializationMode", c) == OK
        assert self.call("fmi2ExitInitializationMode", c) == OK
        return c

    def get_time(self, c):
        t = C.c_double()
        self.call("fmi2GetRealStatus", c, 2, C.byref(t))
        return t.value

    def step(self, c, t, h=1e-3):
        return self.call("fmi2DoStep", c, t, h, 1)

    def outputs(self):
        return [v["vr"] for v in self.vars if v["causality"] == "output" and v["type"] == "Real"]


# Parameter values that pass fmi2SetXXX (each inside its declared range) but make
# initialisation fail together (a model failure that puts the instance in the error state):
# the link's mass, length x massPerLength, overflows. FMUs without such parameters have no
# model failure mode to reach the error state with.
HUGE = 1.7976931348623157e308
ARM_OVERFLOW = [("link[1].length", HUGE), ("link[1].massPerLength", HUGE)]
FAILING = {name: ARM_OVERFLOW for name in
           ("DeLucaSicilianoArm", "KhorramiZhengArm", "InnerLoop", "InversionFeedback", "InversionFeedforward")}


def state_layout(raw):
    """Byte offsets in a serialised state (fmu-export/src/snapshot.rs): the time, each value
    as (tag, offset of its payload), each internal f64."""
    at = 12
    (glen,) = struct.unpack_from("<I", raw, at)
    at += 4 + glen
    time = at
    at += 8
    (n,) = struct.unpack_from("<I", raw, at)
    at += 4
    values = []
    for _ in range(n):
        tag = raw[at]
        values.append((tag, at + 1))
        at += 1 + {0: 8, 1: 4, 2: 1}.get(tag, 0)
        if tag == 3:
            (slen,) = struct.unpack_from("<I", raw, at)
            at += 4 + slen
    (m,) = struct.unpack_from("<I", raw, at)
    at += 4
    return {"time": time, "values": values, "internal": [at + 8 * k for k in range(m)]}


def reseal(raw):
    """Recomputes the FNV-1a checksum in the last 8 bytes, as a forger would."""
    h = 0xcbf29ce484222325
    for b in raw[:-8]:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    raw[-8:] = struct.pack("<Q", h)


class EventInfo(C.Structure):
    _fields_ = [("newDiscreteStatesNeeded", C.c_int), ("terminateSimulation", C.c_int),
                ("nominalsOfContinuousStatesChanged", C.c_int), ("valuesOfContinuousStatesChanged", C.c_int),
                ("nextEventTimeDefined", C.c_int), ("nextEventTime", C.c_double)]


def me_in_state(f, state):
    """An instance in one of the FMI 2.0 Model Exchange states."""
    c = f.instantiate(fmu_type=0)
    assert c, "a Model Exchange instance"
    if state == "instantiated":
        return c
    f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0)
    if state == "error":
        for name, bad in FAILING[f.ident]:
            f.set_real(c, [f.pick(name=name)["vr"]], [bad])
        f.call("fmi2EnterInitializationMode", c)
        expect(f.call("fmi2ExitInitializationMode", c), ERROR, "exit with an invalid parameter")
        return c
    expect(f.call("fmi2EnterInitializationMode", c), OK, "enter initialisation")
    if state == "initializationMode":
        return c
    expect(f.call("fmi2ExitInitializationMode", c), OK, "exit initialisation")
    if state == "eventMode":
        return c
    info = EventInfo()
    expect(f.call("fmi2NewDiscreteStates", c, C.byref(info)), OK, "new discrete states")
    expect(f.call("fmi2EnterContinuousTimeMode", c), OK, "enter continuous time")
    if state == "continuousTimeMode":
        return c
    expect(f.call("fmi2Terminate", c), OK, "terminate")
    return c


# The FMI 2.0 Model Exchange state table (section 3.2.3), written out from the standard and
# independently of the FMU's own tables: calls it does NOT allow in each state.
ME_FORBIDDEN = {
    "instantiated": ["exit", "setTime", "setStates", "enterEventMode", "newDiscreteStates", "enterCT",
                     "completed", "terminate", "doStep", "getReal"],
    "initializationMode": ["setup", "enter", "setTime", "setStates", "enterEventMode", "newDiscreteStates",
                           "enterCT", "completed", "terminate", "doStep"],
    "eventMode": ["setup", "enter", "exit", "enterEventMode", "completed", "doStep"],
    "continuousTimeMode": ["setup", "enter", "exit", "newDiscreteStates", "enterCT", "doStep"],
    "terminated": ["setup", "enter", "exit", "setTime", "setStates", "enterEventMode", "newDiscreteStates",
                   "enterCT", "completed", "terminate", "doStep", "setReal"],
    "error": ["setup", "enter", "exit", "setTime", "setStates", "enterEventMode", "newDiscreteStates",
              "enterCT", "completed", "terminate", "doStep", "setReal"],
}


def expect(status, want, what):
    assert status == want, f"{what}: status {status}, expected {want}"


def logged(fragment):
    texts = [m["text"] for m in LOG if m["status"] in (ERROR, DISCARD)]
    assert any(fragment in t for t in texts), f"no logged error containing '{fragment}' in {texts[-5:]}"
    assert all(m["format"] == "%s" for m in LOG), "a message was passed as the format string"


def in_state(f, state):
    """An instance in one of the FMI 2.0 CS states."""
    c = f.instantiate()
    assert c
    if state == "instantiated":
        return c
    f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0)
    if state == "error":
        for name, bad in FAILING[f.ident]:
            expect(f.set_real(c, [f.pick(name=name)["vr"]], [bad]), OK, f"{name} = {bad} is in its range")
        f.call("fmi2EnterInitializationMode", c)
        expect(f.call("fmi2ExitInitializationMode", c), ERROR, "exit with an invalid parameter")
        logged("must be")
        return c
    f.call("fmi2EnterInitializationMode", c)
    if state == "initializationMode":
        return c
    f.call("fmi2ExitInitializationMode", c)
    if state == "stepComplete":
        return c
    expect(f.call("fmi2Terminate", c), OK, "terminate")
    return c


# The FMI 2.0 Co-Simulation state table, written out from the standard (section 4.2.4) and
# independently of the FMU's own masks: the calls it does NOT allow in each state.
FORBIDDEN = {
    "instantiated": ["exit", "doStep", "terminate", "getReal"],
    "initializationMode": ["setup", "enter", "doStep", "terminate"],
    "stepComplete": ["setup", "enter", "exit"],
    "terminated": ["setup", "enter", "exit", "doStep", "terminate", "setReal"],
    "error": ["setup", "enter", "exit", "doStep", "terminate", "setReal"],
}


def forbidden_call(f, c, call):
    """Makes one call of either state table (Co-Simulation or Model Exchange) by its name."""
    vr = f.vars[0]["vr"]
    ins = f.reals(causality="input")
    set_vr = (ins[0] if ins else f.reals(causality="parameter")[0])["vr"]
    x = (C.c_double * max(f.nx, 1))()
    info = EventInfo()
    a, b = C.c_int(), C.c_int()
    return {
        "setup": lambda: f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0),
        "enter": lambda: f.call("fmi2EnterInitializationMode", c),
        "exit": lambda: f.call("fmi2ExitInitializationMode", c),
        "doStep": lambda: f.step(c, 0.0),
        "terminate": lambda: f.call("fmi2Terminate", c),
        "getReal": lambda: f.get_real(c, [vr])[0],
        "setReal": lambda: f.set_real(c, [set_vr], [0.0]),
        "setTime": lambda: f.call("fmi2SetTime", c, 0.0),
        "setStates": lambda: f.call("fmi2SetContinuousStates", c, x, f.nx),
        "enterEventMode": lambda: f.call("fmi2EnterEventMode", c),
        "newDiscreteStates": lambda: f.call("fmi2NewDiscreteStates", c, C.byref(info)),
        "enterCT": lambda: f.call("fmi2EnterContinuousTimeMode", c),
        "completed": lambda: f.call("fmi2CompletedIntegratorStep", c, 1, C.byref(a), C.byref(b)),
    }[call]()


def wrong_types(text):
    """The configuration with its first number replaced by a string."""
    doc = json.loads(text)

    def swap(node):
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
        for k, v in items:
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                node[k] = "not a number"
                return True
            if swap(v):
                return True
        return False

    assert swap(doc), "the configuration has a number"
    return json.dumps(doc)


def cases(f):
    """Every case, as (name, function) pairs; the list depends on the FMU's variables."""
    out = []
    add = lambda name: (lambda fn: out.append((name, fn)) or fn)
    inputs = f.reals(causality="input")
    fixed = f.reals(causality="parameter", variability="fixed")
    tunable = f.reals(causality="parameter", variability="tunable")
    calculated = [v for v in f.reals(causality="output") if v["initial"] != "exact"]

    @add("null_component_everywhere")
    def _():
        vr = (C.c_uint * 1)(0)
        val = (C.c_double * 1)()
        for s in [f.call("fmi2SetupExperiment", None, 0, 0.0, 0.0, 0, 0.0), f.call("fmi2EnterInitializationMode", None),
                  f.call("fmi2ExitInitializationMode", None), f.call("fmi2DoStep", None, 0.0, 1e-3, 1),
                  f.call("fmi2Terminate", None), f.call("fmi2Reset", None), f.call("fmi2GetReal", None, vr, 1, val),
                  f.call("fmi2SetReal", None, vr, 1, val), f.call("fmi2SetDebugLogging", None, 1, 0, None),
                  f.call("fmi2GetFMUstate", None, None), f.call("fmi2CancelStep", None),
                  f.call("fmi2EnterEventMode", None)]:
            expect(s, ERROR, "call with a NULL component")
        f.lib.fmi2FreeInstance(None)

    @add("foreign_component_pointer")
    def _():
        junk = C.create_string_buffer(256)
        expect(f.call("fmi2DoStep", C.cast(junk, C.c_void_p), 0.0, 1e-3, 1), ERROR, "a pointer that is no instance")

    @add("null_arrays")
    def _():
        c = f.ready()
        val = (C.c_double * 2)()
        vr = (C.c_uint * 2)(f.vars[0]["vr"], f.vars[0]["vr"])
        expect(f.call("fmi2GetReal", c, None, 2, val), ERROR, "vr NULL")
        expect(f.call("fmi2GetReal", c, vr, 2, None), ERROR, "value NULL")
        expect(f.call("fmi2SetReal", c, None, 1, val), ERROR, "vr NULL")
        expect(f.call("fmi2GetReal", c, None, 0, None), OK, "nothing asked")
        logged("is NULL but its length is")

    has_config = any(os.path.exists(f"{f.dir}/resources/{c}") for c in ("controller.json", "arm.json"))
    for which, kwargs, frag in [("null_callbacks", {"callbacks": False}, None), ("null_instance_name", {"name": None}, "instanceName"),
                                ("empty_instance_name", {"name": b""}, "instanceName"), ("empty_guid", {"guid": b""}, "GUID mismatch"),
                                ("wrong_guid", {"guid": b"{00000000-0000-0000-0000-000000000000}"}, "GUID mismatch"),
                                ("bad_fmu_type", {"fmu_type": 7}, "neither Model Exchange"),
                                ("remote_resource_uri", {"resources": b"http://example.invalid/resources"}, "not a file: URI"),
                                ("missing_resources", {"resources": b"file:///nonexistent/resources"}, "cannot read")]:
        if which == "missing_resources" and not has_config:
            continue  # an FMU that reads nothing from resources/ may run without them
        def make(kwargs=kwargs, frag=frag):
            def run():
                assert not f.instantiate(**kwargs), "instantiate must refuse"
                if frag:
                    logged(frag)
            return run
        out.append((which, make()))

    @add("null_resources_uses_the_built_in_configuration")
    def _():
        c = f.lib.fmi2Instantiate(b"x", 1, f.guid.encode(), None, C.byref(f.callbacks), 0, 0)
        assert c, "with no resource location the built-in configuration of this GUID is used"

    # A configuration in resources/ (flexarm's own FMUs): broken copies of it must be refused.
    # Other FMUs (a user's, made with fmu-export: any FMU path works) may have none.
    configs = [c for c in ("controller.json", "arm.json") if os.path.exists(f"{f.dir}/resources/{c}")]
    config = configs[0] if configs else None
    original = open(f"{f.dir}/resources/{config}").read() if config else ""
    for which, text, frag in ([] if not config else [("truncated", original[: len(original) // 2], "invalid"),
                              ("wrong_types", wrong_types(original), "invalid"),
                              ("not_json", "\x00\xff garbage", "invalid"),
                              ("empty", "", "invalid")] + (
            [("unsatisfiable_mode_count", original.replace('"modes": 2', '"modes": 1000', 1), "modes")] if '"modes": 2' in original else [])):
        def make(text=text, frag=frag):
            def run():
                d = tempfile.mkdtemp()
                shutil.copytree(f"{f.dir}/resources", f"{d}/resources")
                with open(f"{d}/resources/{config}", "w") as fh:
                    fh.write(text)
                assert not f.instantiate(resources=f"file://{d}/resources".encode()), "a broken configuration is refused"
                logged(frag)
            return run
        out.append((f"resources_{which}", make()))

    @add("null_logger")
    def _():
        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(0)
        assert not f.lib.fmi2Instantiate(b"x", 1, f.guid.encode(), f.resources.encode(), C.byref(cb), 0, 0)

    # Both state tables, each call it forbids in each state: fmi2Error, a message, no crash.
    for prefix, table, enter, call_of in (("", FORBIDDEN, in_state, forbidden_call),
                                          ("me_", ME_FORBIDDEN, me_in_state, forbidden_call)):
        for state, calls in table.items():
            if state == "error" and f.ident not in FAILING:
                continue
            for call in calls:
                def make(state=state, call=call, enter=enter, call_of=call_of, prefix=prefix):
                    def run():
                        c = enter(f, state)
                        expect(call_of(f, c, call), ERROR, f"{prefix}{call} in state {state}")
                        logged("not a function of" if prefix and call == "doStep" else "not allowed in state")
                        f.lib.fmi2FreeInstance(c)
                    return run
                out.append((f"{prefix}forbidden_{call}_in_{state}", make()))

    @add("me_nominals_right_after_instantiation")
    def _():
        # FMI 2.0 section 3.2.3: the nominals may be read from the Instantiated state on.
        c = me_in_state(f, "instantiated")
        nom = (C.c_double * max(f.nx, 1))()
        expect(f.call("fmi2GetNominalsOfContinuousStates", c, nom, f.nx), OK, "nominals when instantiated")
        assert all(nom[k] > 0 for k in range(f.nx)), "nominals are positive"
        f.lib.fmi2FreeInstance(c)

    @add("me_sequence_and_event_flags")
    def _():
        c = me_in_state(f, "eventMode")
        info = EventInfo(1, 1, 1, 1, 1, 5.0)
        expect(f.call("fmi2NewDiscreteStates", c, C.byref(info)), OK, "new discrete states")
        assert (info.newDiscreteStatesNeeded, info.terminateSimulation, info.nextEventTimeDefined) == (0, 0, 0), \
            "no events: every flag false"
        expect(f.call("fmi2NewDiscreteStates", c, None), ERROR, "NULL event info")
        expect(f.call("fmi2EnterContinuousTimeMode", c), OK, "enter continuous time")
        a, b = C.c_int(1), C.c_int(1)
        expect(f.call("fmi2CompletedIntegratorStep", c, 1, C.byref(a), C.byref(b)), OK, "completed step")
        assert (a.value, b.value) == (0, 0), "completedIntegratorStep asks for no event and no stop"
        expect(f.call("fmi2CompletedIntegratorStep", c, 1, None, None), ERROR, "NULL outputs")
        x, dx, nom = (C.c_double * max(f.nx, 1))(), (C.c_double * max(f.nx, 1))(), (C.c_double * max(f.nx, 1))()
        expect(f.call("fmi2GetContinuousStates", c, x, f.nx), OK, "states")
        expect(f.call("fmi2GetNominalsOfContinuousStates", c, nom, f.nx), OK, "nominals")
        assert all(nom[k] > 0 for k in range(f.nx)), "nominals are positive"
        # A few forward-Euler steps of the FMU's own right-hand side, as an importer does.
        for k in range(5):
            expect(f.call("fmi2SetTime", c, k * 1e-3), OK, "set time")
            expect(f.call("fmi2GetDerivatives", c, dx, f.nx), OK, "derivatives")
            assert all(math.isfinite(dx[i]) for i in range(f.nx)), "finite derivatives"
            for i in range(f.nx):
                x[i] += 1e-3 * dx[i]
            expect(f.call("fmi2SetContinuousStates", c, x, f.nx), OK, "set states")
        s, values = f.get_real(c, f.outputs())
        expect(s, OK, "outputs in continuous-time mode")
        assert all(math.isfinite(v) for v in values)
        expect(f.call("fmi2EnterEventMode", c), OK, "back to event mode")
        expect(f.call("fmi2Terminate", c), OK, "terminate from event mode")

    @add("me_wrong_counts_and_bad_values")
    def _():
        c = me_in_state(f, "continuousTimeMode")
        n = f.nx
        big = (C.c_double * (n + 2))()
        expect(f.call("fmi2GetContinuousStates", c, big, n + 1), ERROR, "one state too many")
        expect(f.call("fmi2GetDerivatives", c, big, n + 1), ERROR, "one derivative too many")
        expect(f.call("fmi2GetNominalsOfContinuousStates", c, big, n + 1), ERROR, "one nominal too many")
        expect(f.call("fmi2SetContinuousStates", c, big, n + 1), ERROR, "one state too many")
        logged("continuous states")
        nz = f.nz
        z = (C.c_double * (nz + 1))()
        expect(f.call("fmi2GetEventIndicators", c, z, nz + 1), ERROR, "one event indicator too many")
        expect(f.call("fmi2GetEventIndicators", c, z if nz else None, nz), OK, "every event indicator")
        if nz:
            expect(f.call("fmi2GetEventIndicators", c, None, nz), ERROR, "NULL event indicators")
        expect(f.call("fmi2GetDerivatives", c, None, 1), ERROR, "NULL derivatives with n > 0")
        expect(f.call("fmi2SetTime", c, math.nan), ERROR, "time NaN")
        expect(f.call("fmi2SetTime", c, math.inf), ERROR, "time Inf")
        if n:
            before = (C.c_double * n)()
            f.call("fmi2GetContinuousStates", c, before, n)
            bad = (C.c_double * n)(*([0.0] * (n - 1) + [math.nan]))
            expect(f.call("fmi2SetContinuousStates", c, bad, n), ERROR, "a NaN state")
            logged("not finite")
            after = (C.c_double * n)()
            f.call("fmi2GetContinuousStates", c, after, n)
            assert list(before) == list(after), "a refused state vector changes nothing"
            if n > 1:
                expect(f.call("fmi2SetContinuousStates", c, before, n - 1), ERROR, "one state too few")
        fixed = f.reals(causality="parameter", variability="fixed")
        for v in fixed[:1]:
            expect(f.set_real(c, [v["vr"]], [float(v["start"])]), ERROR, "a fixed parameter in continuous time")
        tunable = f.reals(causality="parameter", variability="tunable")
        for v in tunable[:1]:
            expect(f.set_real(c, [v["vr"]], [float(v["start"])]), ERROR, "a tunable parameter in continuous time")
            f.call("fmi2EnterEventMode", c)
            expect(f.set_real(c, [v["vr"]], [float(v["start"])]), OK, "a tunable parameter in event mode")
        dx = (C.c_double * max(n, 1))()
        expect(f.call("fmi2GetDerivatives", c, dx, n), OK, "the instance still answers")

    @add("unknown_and_duplicate_value_references")
    def _():
        c = f.ready()
        s, vals = f.get_real(c, [f.outputs()[0], 10**6])
        expect(s, ERROR, "unknown vr")
        logged("unknown value reference 1000000")
        expect(f.get_real(c, [2**32 - 1])[0], ERROR, "vr 2^32-1")
        target = (inputs or tunable or [None])[0]
        if target:
            expect(f.set_real(c, [target["vr"], target["vr"]], [0.0, 1.0]), ERROR, "the same vr twice")
            logged("appears twice")
        ints = [v for v in f.vars if v["type"] == "Integer"]
        if ints:
            expect(f.set_real(c, [ints[0]["vr"]], [1.0]), ERROR, "a Real set on an Integer")
            logged("is Integer, not Real")

    @add("fixed_parameter_after_initialisation")
    def _():
        c0 = f.instantiate()
        for v in [x for x in fixed if x["name"].endswith(("length", "mass", "EI", "inertia"))][:1]:
            expect(f.set_real(c0, [v["vr"]], [-1.0]), ERROR, "a physical parameter below its minimum")
            logged("outside [")
        c = f.ready()
        for v in fixed[:1]:
            expect(f.set_real(c, [v["vr"]], [float(v["start"])]), ERROR, "fixed parameter while stepping")
            logged("fixed parameter")
        for v in tunable[:1]:
            expect(f.set_real(c, [v["vr"]], [float(v["start"])]), OK, "tunable parameter while stepping")

    @add("set_on_an_output")
    def _():
        c = f.ready()
        expect(f.set_real(c, [calculated[0]["vr"]], [1.0]), ERROR, "a calculated output")
        c2 = f.instantiate()
        expect(f.set_real(c2, [calculated[0]["vr"]], [1.0]), ERROR, "a calculated output before init")

    @add("non_finite_inputs_and_parameters")
    def _():
        c = f.instantiate()
        for v in (inputs[:1] + fixed[:1]):
            for bad in (math.nan, math.inf, -math.inf):
                expect(f.set_real(c, [v["vr"]], [bad]), ERROR, f"{v['name']} = {bad}")
        logged("not finite")
        f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0)
        f.call("fmi2EnterInitializationMode", c)
        expect(f.call("fmi2ExitInitializationMode", c), OK, "the refused values had no effect")
        for v in inputs[:1]:
            expect(f.set_real(c, [v["vr"]], [math.nan]), ERROR, "NaN input while stepping")
        expect(f.step(c, 0.0), OK, "a step after a refused input")

    @add("bad_step_sizes")
    def _():
        c = f.ready()
        for h in (0.0, -1e-3, math.nan, math.inf):
            expect(f.step(c, 0.0, h), ERROR, f"h = {h}")
        logged("communicationStepSize must be finite and > 0")
        expect(f.step(c, 1.0, 1e-3), ERROR, "a communication point that does not match")
        logged("does not match")
        expect(f.step(c, math.nan, 1e-3), ERROR, "t = NaN")
        expect(f.step(c, 0.0, 1e-3), OK, "the instance is still usable")

    @add("stop_time_is_enforced")
    def _():
        c = f.instantiate()
        f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 1, 0.01)
        f.call("fmi2EnterInitializationMode", c)
        f.call("fmi2ExitInitializationMode", c)
        t = 0.0
        for k in range(10):
            # t accumulated as importers do: the last step ends at 0.01 up to rounding.
            expect(f.step(c, t, 1e-3), OK, f"step {k + 1} of 10 up to the stop time")
            t += 1e-3
        expect(f.step(c, t, 1e-3), ERROR, "a step past the stop time")
        logged("past the stop time")
        c2 = f.instantiate()
        f.call("fmi2SetupExperiment", c2, 0, 0.0, 0.0, 0, 0.01)
        f.call("fmi2EnterInitializationMode", c2)
        f.call("fmi2ExitInitializationMode", c2)
        expect(f.step(c2, 0.0, 0.02), OK, "no stop time defined: any step")

    @add("declared_ranges_are_what_set_accepts")
    def _():
        tested = 0
        for v in f.vars:
            if v["causality"] != "parameter" or v["type"] not in ("Real", "Integer"):
                continue
            for bound, outside in (("min", -math.inf), ("max", math.inf)):
                if v[bound] is None:
                    continue
                c = f.instantiate()
                if v["type"] == "Real":
                    at, beyond = float(v[bound]), math.nextafter(float(v[bound]), outside)
                    setter = f.set_real
                else:
                    at = int(v[bound])
                    beyond = at - 1 if bound == "min" else at + 1
                    setter = f.set_integer
                expect(setter(c, [v["vr"]], [at]), OK, f"{v['name']} = its {bound} {at}")
                expect(setter(c, [v["vr"]], [beyond]), ERROR, f"{v['name']} = {beyond}, beyond its {bound}")
                f.lib.fmi2FreeInstance(c)
                tested += 1
        if tested:
            logged("outside [")

    @add("restored_states_are_validated")
    def _():
        c = f.ready()
        for k in range(3):
            f.step(c, k * 1e-3)
        st = C.c_void_p()
        f.call("fmi2GetFMUstate", c, C.byref(st))
        size = C.c_size_t()
        f.call("fmi2SerializedFMUstateSize", c, st, C.byref(size))
        buf = C.create_string_buffer(size.value)
        f.call("fmi2SerializeFMUstate", c, st, buf, size.value)
        good = bytearray(buf.raw)
        layout = state_layout(good)
        edits = {"time": [("time", math.nan)], "time_inf": [("time", math.inf)]}
        first_real = next(i for i, (tag, _) in enumerate(layout["values"]) if tag == 0)
        edits["a_value"] = [("value", first_real, math.nan)]
        if layout["internal"]:
            edits["internal"] = [("internal", k, math.nan) for k in range(len(layout["internal"]))]
        for what, changes in edits.items():
            bad = bytearray(good)
            for change in changes:
                if change[0] == "time":
                    off = layout["time"]
                elif change[0] == "value":
                    off = layout["values"][change[1]][1]
                else:
                    off = layout["internal"][change[1]]
                bad[off:off + 8] = struct.pack("<d", change[-1])
            reseal(bad)
            st2 = C.c_void_p()
            d = f.call("fmi2DeSerializeFMUstate", c, bytes(bad), len(bad), C.byref(st2))
            s = f.call("fmi2SetFMUstate", c, st2) if d == OK else d
            expect(s, ERROR, f"a state with a non-finite {what} (checksum recomputed)")
            logged("not finite")
        # The instance is unchanged: its time check still holds and it steps on.
        expect(f.step(c, 1.0, 1e-3), ERROR, "a wrong communication point after the refused states")
        expect(f.step(c, 3e-3, 1e-3), OK, "the instance steps on")

    @add("non_finite_outputs_are_never_ok")
    def _():
        for v in inputs:
            c = f.ready()
            f.set_real(c, [v["vr"]], [1e308])
            s1 = f.step(c, 0.0)
            for _ in range(20):
                if s1 != OK:
                    break
                s1 = f.step(c, f.get_time(c))
            s, values = f.get_real(c, f.outputs())
            assert s == ERROR or all(math.isfinite(x) for x in values), \
                f"{v['name']} = 1e308: fmi2GetReal returned {s} with {values[:4]}..."
            f.lib.fmi2FreeInstance(c)

    @add("huge_step")
    def _():
        c = f.ready()
        s = f.step(c, 0.0, 1e6)
        assert s in (OK, ERROR), f"status {s}"
        if s == ERROR:
            logged("")

    @add("stepping_after_an_error")
    def _():
        if f.ident not in FAILING:
            return
        c = in_state(f, "error")
        expect(f.step(c, 0.0), ERROR, "step in the error state")
        expect(f.call("fmi2Reset", c), OK, "reset from the error state")

    @add("second_terminate_and_reset_then_reuse")
    def _():
        c = f.ready()
        for k in range(5):
            f.step(c, k * 1e-3)
        s1, before = f.get_real(c, f.outputs())
        expect(f.call("fmi2Terminate", c), OK, "terminate")
        expect(f.call("fmi2Terminate", c), ERROR, "second terminate")
        expect(f.call("fmi2Reset", c), OK, "reset")
        f.call("fmi2SetupExperiment", c, 0, 0.0, 0.0, 0, 0.0)
        f.call("fmi2EnterInitializationMode", c)
        expect(f.call("fmi2ExitInitializationMode", c), OK, "init after reset")
        for k in range(5):
            expect(f.step(c, k * 1e-3), OK, "step after reset")
        s2, after = f.get_real(c, f.outputs())
        assert before == after, "a reset instance repeats the run exactly"

    @add("state_round_trip_bit_identical")
    def _():
        c = f.ready()
        for v in inputs[:2]:
            f.set_real(c, [v["vr"]], [0.01])
        for k in range(50):
            f.step(c, k * 1e-3)
        st = C.c_void_p()
        expect(f.call("fmi2GetFMUstate", c, C.byref(st)), OK, "get state")
        for k in range(50, 100):
            f.step(c, k * 1e-3)
        first = f.get_real(c, f.outputs())[1]
        expect(f.call("fmi2SetFMUstate", c, st), OK, "set state")
        for k in range(50, 100):
            f.step(c, k * 1e-3)
        assert f.get_real(c, f.outputs())[1] == first, "get/step/set/step is not bit-identical"
        size = C.c_size_t()
        f.call("fmi2SerializedFMUstateSize", c, st, C.byref(size))
        buf = C.create_string_buffer(size.value)
        expect(f.call("fmi2SerializeFMUstate", c, st, buf, size.value), OK, "serialize")
        expect(f.call("fmi2SerializeFMUstate", c, st, buf, size.value - 1), ERROR, "serialize into a short buffer")
        f.call("fmi2FreeFMUstate", c, C.byref(st))
        assert not st.value, "free sets the state to NULL"
        f.lib.fmi2FreeInstance(c)
        c2 = f.ready()
        st2 = C.c_void_p()
        expect(f.call("fmi2DeSerializeFMUstate", c2, buf.raw, size.value, C.byref(st2)), OK, "deserialize")
        expect(f.call("fmi2SetFMUstate", c2, st2), OK, "set a deserialised state")
        for k in range(50, 100):
            f.step(c2, k * 1e-3)
        assert f.get_real(c2, f.outputs())[1] == first, "serialise/free/deserialise is not bit-identical"
        with open(os.environ["ROBUSTNESS_STATE_FILE"], "wb") as fh:
            fh.write(buf.raw)
        with open(os.environ["ROBUSTNESS_STATE_FILE"] + ".expected", "w") as fh:
            json.dump(first, fh)

    @add("foreign_states")
    def _():
        c1, c2 = f.ready(), f.ready()
        st = C.c_void_p()
        f.call("fmi2GetFMUstate", c1, C.byref(st))
        expect(f.call("fmi2SetFMUstate", c2, st), ERROR, "a state of another instance")
        expect(f.call("fmi2FreeFMUstate", c2, C.byref(st)), ERROR, "freeing another instance's state")
        junk = C.create_string_buffer(b"x" * 64)
        expect(f.call("fmi2SetFMUstate", c1, C.cast(junk, C.c_void_p)), ERROR, "a pointer that is no state")
        size = C.c_size_t()
        f.call("fmi2SerializedFMUstateSize", c1, st, C.byref(size))
        buf = C.create_string_buffer(size.value)
        f.call("fmi2SerializeFMUstate", c1, st, buf, size.value)
        raw = buf.raw
        rng = random.Random(1)
        bad = [raw[:n] for n in (0, 1, 8, 12, len(raw) // 2, len(raw) - 1)]
        bad += [bytes(rng.randrange(256) for _ in range(rng.randrange(1, 400))) for _ in range(20)]
        flipped = bytearray(raw)
        flipped[len(raw) // 3] ^= 0x55
        bad.append(bytes(flipped))
        other = os.environ.get("ROBUSTNESS_FOREIGN_STATE")
        if other and os.path.exists(other):
            bad.append(open(other, "rb").read())
        for b in bad:
            st3 = C.c_void_p()
            expect(f.call("fmi2DeSerializeFMUstate", c1, b, len(b), C.byref(st3)), ERROR, f"{len(b)} bad bytes")
        logged("serialised")

    @add("state_from_another_process")
    def _():
        path = os.environ["ROBUSTNESS_STATE_FILE"]
        if not os.path.exists(path):
            return  # written by state_round_trip_bit_identical, run before
        data = open(path, "rb").read()
        first = json.load(open(path + ".expected"))
        c = f.ready()
        st = C.c_void_p()
        expect(f.call("fmi2DeSerializeFMUstate", c, data, len(data), C.byref(st)), OK, "deserialize in a new process")
        f.call("fmi2SetFMUstate", c, st)
        for k in range(50, 100):
            f.step(c, k * 1e-3)
        assert f.get_real(c, f.outputs())[1] == first, "the state continues bit-identically in a new process"

    @add("log_categories_and_hostile_text")
    def _():
        c = f.ready()
        cats = (C.c_char_p * 2)(b"logAll", b"logNoSuchThing")
        expect(f.call("fmi2SetDebugLogging", c, 1, 2, cats), ERROR, "an unknown category")
        logged("unknown log category")
        expect(f.call("fmi2SetDebugLogging", c, 1, 1, (C.c_char_p * 1)(b"logStatusError")), OK, "a known category")
        expect(f.call("fmi2SetDebugLogging", c, 1, 1, (C.c_char_p * 1)(None)), ERROR, "a NULL category name")
        c2 = f.instantiate(name=b"%s%n%x%p\xff\xfe%%")
        assert c2, "a hostile instance name is only data"
        f.step(c2, 0.0)  # wrong state: logs with that name
        f.call("fmi2SetDebugLogging", c2, 1, 1, (C.c_char_p * 1)(b"%s%n\xff"))

    @add("unsupported_functions")
    def _():
        c = f.ready()
        expect(f.call("fmi2CancelStep", c), ERROR, "cancel a synchronous step")
        expect(f.call("fmi2EnterEventMode", c), ERROR, "Model Exchange")
        if not f.derivatives:
            expect(f.call("fmi2GetDirectionalDerivative", c, None, 0, None, 0, None, None), ERROR,
                   "directional derivatives")
        t = C.c_double()
        expect(f.call("fmi2GetRealStatus", c, 2, C.byref(t)), OK, "last successful time")

    @add("directional_derivatives")
    def _():
        if not f.derivatives:
            return
        c = f.ready()
        U, D = C.c_uint * 1, C.c_double * 1
        out = next((v for v in f.vars if v["causality"] == "output" and v["type"] == "Real"), None)
        known = next((v for v in f.vars if v["causality"] == "input" and v["type"] == "Real"), None)
        param = next((v for v in f.vars if v["causality"] == "parameter" and v["type"] == "Real"), None)
        call = lambda u, nu, k, nk, s, o: f.call("fmi2GetDirectionalDerivative", c, u, nu, k, nk, s, o)  # noqa: E731
        expect(call(None, 0, None, 0, None, None), OK, "an empty request")
        expect(call(None, 1, None, 0, None, D()), ERROR, "NULL unknowns with a count")
        expect(call(U(out["vr"]), 1, None, 1, D(1.0), D()), ERROR, "NULL knowns with a count")
        expect(call(U(out["vr"]), 1, U(10 ** 6), 1, D(1.0), D()), ERROR, "an unknown known")
        expect(call(U(10 ** 6), 1, U(out["vr"]), 1, D(1.0), D()), ERROR, "an unknown unknown")
        if param is not None:
            expect(call(U(out["vr"]), 1, U(param["vr"]), 1, D(1.0), D()), ERROR, "a parameter as known")
        if known is not None:
            expect(call(U(known["vr"]), 1, U(known["vr"]), 1, D(1.0), D()), ERROR, "an input as unknown")
            expect(call(U(out["vr"]), 1, U(known["vr"]), 1, D(float("nan")), D()), ERROR, "a NaN seed")
            expect(call(U(out["vr"]), 1, U(known["vr"]), 1, D(1.0), None), ERROR, "a NULL result")
            expect(call(U(out["vr"]), 1, U(known["vr"]), 1, D(1.0), D()), OK, "a good request")
        f.lib.fmi2Terminate(c)
        expect(call(None, 0, None, 0, None, None), OK, "terminated: still answers")
        f.lib.fmi2FreeInstance(c)

    @add("many_instances")
    def _():
        cs = [f.ready() for _ in range(64)]
        for c in cs:
            f.step(c, 0.0)
        for c in cs:
            f.lib.fmi2FreeInstance(c)
        for c in cs[:4]:
            expect(f.step(c, 1e-3), ERROR, "a freed instance")
        # The handle checked last on this thread (the ABI caches that check) is refused
        # right after its free, and a new instance in between does not revive it.
        c = f.ready()
        f.step(c, 0.0)
        f.lib.fmi2FreeInstance(c)
        expect(f.step(c, 1e-3), ERROR, "the handle used just before its free")
        d = f.ready()
        f.step(d, 0.0)
        if d != c:
            expect(f.step(c, 1e-3), ERROR, "a freed handle after a new instantiate")
            # Not counted: whether the allocator hands d the freed address varies from build to
            # build, and docs/robustness.md quotes the totals.
            CALLS["error"] -= 1
        f.lib.fmi2FreeInstance(d)

    return out


def run_in_child(fn):
    """Runs fn in a forked child; returns ('ok'|'failed: ...'|'crash: SIG'|'hang', errors)."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        outcome = "ok"
        try:
            fn()
        except AssertionError as e:
            outcome = f"failed: {e}"
        except Exception as e:  # noqa: BLE001 - any surprise is a failure of the case
            outcome = f"failed: {type(e).__name__}: {e}"
        os.write(w, json.dumps({"outcome": outcome, "errors": CALLS["error"]}).encode())
        os._exit(0)
    os.close(w)
    ready, _, _ = select.select([r], [], [], TIMEOUT)
    if not ready:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        return "hang", 0
    data = b""
    while chunk := os.read(r, 65536):
        data += chunk
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return f"crash: {signal.Signals(os.WTERMSIG(status)).name}", 0
    if not data:
        return "crash: child exited without a report", 0
    rep = json.loads(data)
    return rep["outcome"], rep["errors"]


def run_cases(ident, named_cases):
    """Every case in its own child; the report both suites print (robustness3.py too)."""
    report = {"fmu": ident, "cases": {}}
    for name, fn in named_cases:
        report["cases"][name] = dict(zip(("outcome", "errors"), run_in_child(fn)))
    outcomes = [c["outcome"] for c in report["cases"].values()]
    report["summary"] = {
        "cases": len(outcomes),
        "errors_returned": sum(c["errors"] for c in report["cases"].values()),
        "passed": outcomes.count("ok"),
        "crashes": sum(o.startswith("crash") for o in outcomes),
        "hangs": outcomes.count("hang"),
        "failed": sum(o.startswith("failed") for o in outcomes),
    }
    return report


def main():
    f = Fmu(sys.argv[1])
    tmp = tempfile.mkdtemp()
    os.environ.setdefault("ROBUSTNESS_STATE_FILE", os.path.join(tmp, f"{f.ident}.state"))
    report = run_cases(f.ident, cases(f))
    shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(report))


if __name__ == "__main__":
    main()
