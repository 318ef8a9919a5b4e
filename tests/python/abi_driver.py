"""Drives a packaged FMU over its raw C ABI (ctypes) through one named case, then prints a
JSON report: the statuses returned, the messages logged, and what the case measured.

    python abi_driver.py FMU CASE

Run by test_c_abi.py in a child process per case, so that a crash or hang of the FMU is
recorded as such instead of taking the test runner down.
"""

import ctypes as C
import json
import math
import sys
import tempfile
import xml.etree.ElementTree as ET

from fmpy import extract
from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CallbackAllocateMemoryTYPE, \
    fmi2CallbackFreeMemoryTYPE, fmi2StepFinishedTYPE

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
LOG = []


# The message text arrives as the variadic argument after the "%s" format; ctypes cannot
# declare variadic callbacks, so a C-level trampoline would be needed to read it. Instead the
# driver declares the logger with one extra char* parameter, which on x86-64 System V is passed
# exactly like the first variadic argument.
LOGGER_WITH_TEXT = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)


@LOGGER_WITH_TEXT
def logger_text(env, name, status, category, fmt, text):
    LOG.append({"status": status, "category": (category or b"").decode(errors="replace"),
                "format": (fmt or b"").decode(errors="replace"),
                "text": (text or b"").decode(errors="replace")})


class Fmu:
    def __init__(self, path):
        self.dir = str(extract(path, unzipdir=tempfile.mkdtemp()))
        root = ET.parse(f"{self.dir}/modelDescription.xml").getroot()
        self.guid = root.get("guid")
        ident = root.find("CoSimulation").get("modelIdentifier")
        self.vr = {v.get("name"): int(v.get("valueReference")) for v in root.iter("ScalarVariable")}
        self.lib = C.CDLL(f"{self.dir}/binaries/linux64/{ident}.so")
        self.resources = "file://" + self.dir + "/resources"
        L = self.lib
        L.fmi2Instantiate.restype = C.c_void_p
        L.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_void_p, C.c_int, C.c_int]
        for f in ["fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset"]:
            getattr(L, f).argtypes = [C.c_void_p]
        L.fmi2FreeInstance.argtypes = [C.c_void_p]
        L.fmi2FreeInstance.restype = None
        L.fmi2SetupExperiment.argtypes = [C.c_void_p, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]
        L.fmi2DoStep.argtypes = [C.c_void_p, C.c_double, C.c_double, C.c_int]
        L.fmi2GetReal.argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]
        L.fmi2SetReal.argtypes = [C.c_void_p, C.POINTER(C.c_uint), C.c_size_t, C.POINTER(C.c_double)]
        L.fmi2SetDebugLogging.argtypes = [C.c_void_p, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]
        L.fmi2GetFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        L.fmi2SetFMUstate.argtypes = [C.c_void_p, C.c_void_p]
        L.fmi2FreeFMUstate.argtypes = [C.c_void_p, C.POINTER(C.c_void_p)]
        L.fmi2SerializedFMUstateSize.argtypes = [C.c_void_p, C.c_void_p, C.POINTER(C.c_size_t)]
        L.fmi2SerializeFMUstate.argtypes = [C.c_void_p, C.c_void_p, C.c_char_p, C.c_size_t]
        L.fmi2DeSerializeFMUstate.argtypes = [C.c_void_p, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]
        L.fmi2GetVersion.restype = C.c_char_p
        L.fmi2GetTypesPlatform.restype = C.c_char_p
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = C.cast(logger_text, fmi2CallbackLoggerTYPE)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(0)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(0)
        self.callbacks.stepFinished = fmi2StepFinishedTYPE(0)
        self.callbacks.componentEnvironment = None

    def instantiate(self, name=b"inst", fmu_type=1, guid=None, resources=None, callbacks=True):
        cb = C.byref(self.callbacks) if callbacks else None
        guid = self.guid.encode() if guid is None else guid
        res = self.resources.encode() if resources is None else resources
        return self.lib.fmi2Instantiate(name, fmu_type, guid, res, cb, 0, 0)

    def get(self, c, names):
        vrs = (C.c_uint * len(names))(*[self.vr[n] for n in names])
        out = (C.c_double * len(names))()
        s = self.lib.fmi2GetReal(c, vrs, len(names), out)
        return s, list(out)

    def set(self, c, values):
        vrs = (C.c_uint * len(values))(*[self.vr[n] for n in values])
        vals = (C.c_double * len(values))(*values.values())
        return self.lib.fmi2SetReal(c, vrs, len(values), vals)

    def ready(self, **start):
        c = self.instantiate()
        assert c
        if start:
            assert self.set(c, start) == OK
        assert self.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == OK
        assert self.lib.fmi2EnterInitializationMode(c) == OK
        assert self.lib.fmi2ExitInitializationMode(c) == OK
        return c


def errors_logged():
    return [m for m in LOG if m["status"] == ERROR]


# --- cases: each returns a dict merged into the report -------------------------------------

def case_wrong_guid(f):
    return {"component_null": not f.instantiate(guid=b"{00000000-0000-0000-0000-000000000000}")}


def case_empty_guid(f):
    return {"component_null": not f.instantiate(guid=b"")}


def case_null_callbacks(f):
    return {"component_null": not f.instantiate(callbacks=False)}


def case_null_logger(f):
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(0)
    c = f.lib.fmi2Instantiate(b"x", 1, f.guid.encode(), f.resources.encode(), C.byref(cb), 0, 0)
    return {"component_null": not c}


def case_null_instance_name(f):
    return {"component_null": not f.instantiate(name=None)}


def case_model_exchange_type(f):
    return {"component_null": not f.instantiate(fmu_type=0)}


def case_missing_resources(f):
    return {"component_null": not f.instantiate(resources=b"file:///nonexistent/folder")}


def case_null_resources_uses_builtin(f):
    c = f.instantiate(resources=None)
    c2 = f.lib.fmi2Instantiate(b"y", 1, f.guid.encode(), None, C.byref(f.callbacks), 0, 0)
    return {"component_null": not c2}


def case_out_of_order(f):
    c = f.instantiate()
    statuses = {
        "doStep_before_init": f.lib.fmi2DoStep(c, 0.0, 1e-3, 1),
        "exit_before_enter": f.lib.fmi2ExitInitializationMode(c),
        "terminate_before_init": f.lib.fmi2Terminate(c),
    }
    f.lib.fmi2EnterInitializationMode(c)
    statuses["setup_in_init"] = f.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    statuses["enter_twice"] = f.lib.fmi2EnterInitializationMode(c)
    f.lib.fmi2ExitInitializationMode(c)
    statuses["terminate"] = f.lib.fmi2Terminate(c)
    statuses["terminate_twice"] = f.lib.fmi2Terminate(c)
    statuses["doStep_after_terminate"] = f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)
    statuses["reset"] = f.lib.fmi2Reset(c)
    statuses["enter_after_reset"] = f.lib.fmi2EnterInitializationMode(c)
    f.lib.fmi2FreeInstance(c)
    return {"statuses": statuses}


def case_unknown_vr(f):
    c = f.ready()
    vrs = (C.c_uint * 2)(0, 999999)
    out = (C.c_double * 2)(-1.0, -1.0)
    s = f.lib.fmi2GetReal(c, vrs, 2, out)
    null = f.lib.fmi2GetReal(c, None, 3, out)
    return {"statuses": {"get_unknown": s, "get_null_vr": null}, "untouched": list(out) == [-1.0, -1.0]}


def case_bad_step_sizes(f):
    c = f.ready()
    statuses = {
        "h_zero": f.lib.fmi2DoStep(c, 0.0, 0.0, 1),
        "h_negative": f.lib.fmi2DoStep(c, 0.0, -1e-3, 1),
        "h_nan": f.lib.fmi2DoStep(c, 0.0, math.nan, 1),
        "t_mismatch": f.lib.fmi2DoStep(c, 5.0, 1e-3, 1),
        "h_huge": f.lib.fmi2DoStep(c, 0.0, 1e6, 1),
    }
    return {"statuses": statuses}


def case_good_step_after_bad_one(f):
    c = f.ready()
    f.lib.fmi2DoStep(c, 0.0, -1.0, 1)
    return {"statuses": {"step": f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)}}


def case_nan_torque(f):
    c = f.ready()
    statuses = {
        "nan": f.set(c, {"joint[1].torque": math.nan}),
        "inf": f.set(c, {"joint[2].torque": math.inf}),
    }
    s, vals = f.get(c, ["joint[1].torque"])
    statuses["step_after"] = f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)
    return {"statuses": statuses, "torque_kept": vals[0]}


def case_invalid_parameter(f):
    c = f.instantiate()
    statuses = {"set_negative_length": f.set(c, {"link[2].length": -1.0})}
    statuses["set_zero_length"] = f.set(c, {"link[2].length": 0.0})
    f.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    f.lib.fmi2EnterInitializationMode(c)
    statuses["exit_init"] = f.lib.fmi2ExitInitializationMode(c)
    statuses["step_after_error"] = f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)
    statuses["reset"] = f.lib.fmi2Reset(c)
    f.lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
    f.lib.fmi2EnterInitializationMode(c)
    statuses["exit_init_after_reset"] = f.lib.fmi2ExitInitializationMode(c)
    statuses["step_after_reset"] = f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)
    return {"statuses": statuses}


def case_fixed_parameter_after_init(f):
    c = f.ready()
    return {"statuses": {"set_length": f.set(c, {"link[2].length": 0.7}),
                         "set_output": f.set(c, {"joint[1].angle": 0.1}),
                         "set_tunable": f.set(c, {"solver.maxStep": 5e-4})}}


def case_percent_in_instance_name(f):
    c = f.instantiate(name=b"%s%n%x\xff\xfe")
    f.lib.fmi2DoStep(c, 0.0, 1e-3, 1)
    return {"component_null": not c}


def case_unknown_log_category(f):
    c = f.ready()
    cats = (C.c_char_p * 1)(b"logNoSuchThing")
    ok_cats = (C.c_char_p * 1)(b"logAll")
    return {"statuses": {"unknown": f.lib.fmi2SetDebugLogging(c, 1, 1, cats),
                         "known": f.lib.fmi2SetDebugLogging(c, 1, 1, ok_cats)}}


def case_state_round_trip(f):
    """get, step, set, step again: bit-identical; serialize into a new instance: identical."""
    names = [n for n in f.vr if n.endswith((".angle", ".rate", ".q"))]
    c = f.ready(**{"joint[1].torque": 0.01, "joint[2].torque": -0.003})
    for k in range(100):
        f.lib.fmi2DoStep(c, k * 1e-3, 1e-3, 1)
    state = C.c_void_p()
    assert f.lib.fmi2GetFMUstate(c, C.byref(state)) == OK
    for k in range(100, 200):
        f.lib.fmi2DoStep(c, k * 1e-3, 1e-3, 1)
    _, first = f.get(c, names)
    set_status = f.lib.fmi2SetFMUstate(c, state)
    for k in range(100, 200):
        f.lib.fmi2DoStep(c, k * 1e-3, 1e-3, 1)
    _, second = f.get(c, names)
    size = C.c_size_t()
    f.lib.fmi2SerializedFMUstateSize(c, state, C.byref(size))
    buf = C.create_string_buffer(size.value)
    ser = f.lib.fmi2SerializeFMUstate(c, state, buf, size.value)
    f.lib.fmi2FreeFMUstate(c, C.byref(state))
    f.lib.fmi2FreeInstance(c)
    c2 = f.ready()
    state2 = C.c_void_p()
    des = f.lib.fmi2DeSerializeFMUstate(c2, buf.raw, size.value, C.byref(state2))
    f.lib.fmi2SetFMUstate(c2, state2)
    for k in range(100, 200):
        f.lib.fmi2DoStep(c2, k * 1e-3, 1e-3, 1)
    _, third = f.get(c2, names)
    corrupt = bytearray(buf.raw)
    corrupt[len(corrupt) // 2] ^= 0xFF
    state3 = C.c_void_p()
    bad = f.lib.fmi2DeSerializeFMUstate(c2, bytes(corrupt), len(corrupt), C.byref(state3))
    truncated = f.lib.fmi2DeSerializeFMUstate(c2, buf.raw[:20], 20, C.byref(state3))
    return {"statuses": {"set": set_status, "serialize": ser, "deserialize": des,
                         "corrupt": bad, "truncated": truncated},
            "moved": first != [0.0] * len(first),
            "identical_after_set": first == second, "identical_after_deserialize": first == third}


def main():
    fmu, case = sys.argv[1], sys.argv[2]
    f = Fmu(fmu)
    report = globals()[f"case_{case}"](f)
    report["log"] = LOG
    report["version"] = f.lib.fmi2GetVersion().decode()
    print(json.dumps(report))


if __name__ == "__main__":
    main()
