"""Black-box robustness suite for FMI 3.0 FMUs: drives one packaged FMI 3.0 FMU over its raw C
ABI (ctypes), each case in a forked child process (robustness.run_in_child) so that a crash or
a hang is recorded instead of taking the suite down.

    python robustness3.py FMU3

Prints one JSON report like robustness.py. Expectations follow the FMI 3.0 standard: a wrong
call returns fmi3Error, logs a message through the logMessage callback, and leaves the process
alive; the state tables below are written out from the standard (sections 3.2 and 4.2 of FMI
3.0), independently of the FMU's own tables. Works on any FMI 3.0 FMU with Float64 variables.
"""

import ctypes as C
import json
import math
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET

from fmpy import extract

import robustness
from robustness import run_cases

OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
LOG = []
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)


@LOGGER
def logger(env, status, category, message):
    LOG.append({"status": status, "text": (message or b"").decode(errors="replace")})


B, D, U, S, P = C.c_bool, C.c_double, C.c_uint, C.c_size_t, C.c_void_p
PD, PU, PB = C.POINTER(D), C.POINTER(U), C.POINTER(B)


class Fmu3:
    def __init__(self, path):
        self.dir = str(extract(path, unzipdir=tempfile.mkdtemp()))
        root = ET.parse(f"{self.dir}/modelDescription.xml").getroot()
        assert root.get("fmiVersion") == "3.0"
        self.token = root.get("instantiationToken").encode()
        self.ident = root.find("CoSimulation").get("modelIdentifier")
        self.me = root.find("ModelExchange") is not None
        self.vars = [{"name": v.get("name"), "vr": int(v.get("valueReference")), "type": v.tag,
                      "causality": v.get("causality"), "variability": v.get("variability"),
                      "min": v.get("min"), "max": v.get("max")}
                     for v in root.find("ModelVariables")]
        self.nx = len(root.find("ModelStructure").findall("ContinuousStateDerivative"))
        self.derivatives = root.find("CoSimulation").get("providesDirectionalDerivatives") == "true"
        self.lib = C.CDLL(f"{self.dir}/binaries/x86_64-linux/{self.ident}.so")
        self.res = (self.dir + "/resources/").encode()
        L = self.lib
        L.fmi3InstantiateCoSimulation.restype = P
        L.fmi3InstantiateCoSimulation.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, B, B, B, B, PU, S, P,
                                                  LOGGER, P]
        L.fmi3InstantiateModelExchange.restype = P
        L.fmi3InstantiateModelExchange.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, B, B, P, LOGGER]
        L.fmi3InstantiateScheduledExecution.restype = P
        L.fmi3InstantiateScheduledExecution.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, B, B, P, LOGGER,
                                                        P, P, P]
        L.fmi3FreeInstance.argtypes = [P]
        L.fmi3FreeInstance.restype = None
        for f in ["fmi3ExitInitializationMode", "fmi3EnterEventMode", "fmi3Terminate", "fmi3Reset",
                  "fmi3EnterContinuousTimeMode", "fmi3EnterStepMode", "fmi3EnterConfigurationMode",
                  "fmi3ExitConfigurationMode", "fmi3EvaluateDiscreteStates"]:
            getattr(L, f).argtypes = [P]
        L.fmi3EnterInitializationMode.argtypes = [P, B, D, D, B, D]
        L.fmi3DoStep.argtypes = [P, D, D, B, PB, PB, PB, PD]
        L.fmi3GetFloat64.argtypes = [P, PU, S, PD, S]
        L.fmi3SetFloat64.argtypes = [P, PU, S, PD, S]
        L.fmi3GetInt32.argtypes = [P, PU, S, C.POINTER(C.c_int32), S]
        L.fmi3GetUInt64.argtypes = [P, PU, S, C.POINTER(C.c_uint64), S]
        L.fmi3SetBoolean.argtypes = [P, PU, S, C.POINTER(C.c_uint8), S]
        L.fmi3GetClock.argtypes = [P, PU, S, PB]
        L.fmi3SetTime.argtypes = [P, D]
        L.fmi3SetContinuousStates.argtypes = [P, PD, S]
        L.fmi3GetContinuousStateDerivatives.argtypes = [P, PD, S]
        L.fmi3GetContinuousStates.argtypes = [P, PD, S]
        L.fmi3GetNumberOfContinuousStates.argtypes = [P, C.POINTER(S)]
        L.fmi3UpdateDiscreteStates.argtypes = [P, PB, PB, PB, PB, PB, PD]
        L.fmi3CompletedIntegratorStep.argtypes = [P, B, PB, PB]
        L.fmi3GetFMUState.argtypes = [P, C.POINTER(P)]
        L.fmi3SetFMUState.argtypes = [P, P]
        L.fmi3FreeFMUState.argtypes = [P, C.POINTER(P)]
        L.fmi3SerializedFMUStateSize.argtypes = [P, P, C.POINTER(S)]
        L.fmi3SerializeFMUState.argtypes = [P, P, C.POINTER(C.c_uint8), S]
        L.fmi3DeserializeFMUState.argtypes = [P, C.POINTER(C.c_uint8), S, C.POINTER(P)]
        L.fmi3SetDebugLogging.argtypes = [P, B, S, C.POINTER(C.c_char_p)]
        L.fmi3GetDirectionalDerivative.argtypes = [P, PU, S, PU, S, PD, S, PD, S]
        L.fmi3GetAdjointDerivative.argtypes = [P, PU, S, PU, S, PD, S, PD, S]

    def call(self, name, *args):
        status = getattr(self.lib, name)(*args)
        if status == ERROR:
            robustness.CALLS["error"] += 1
        return status

    def cs(self, name=b"i", token=None, res=None, event_mode=False):
        return self.lib.fmi3InstantiateCoSimulation(name, token or self.token, res or self.res, False, False,
                                                    event_mode, False, None, 0, None, logger, None)

    def model_exchange(self):
        return self.lib.fmi3InstantiateModelExchange(b"m", self.token, self.res, False, False, None, logger)

    def reals(self, **kw):
        return [v for v in self.vars if v["type"] == "Float64" and all(v.get(k) == x for k, x in kw.items())]

    def get(self, c, vrs, n_values=None):
        out = (D * max(len(vrs), 1))()
        st = self.call("fmi3GetFloat64", c, (U * len(vrs))(*vrs), len(vrs), out,
                       len(vrs) if n_values is None else n_values)
        return st, list(out)[:len(vrs)]

    def set(self, c, vrs, xs):
        return self.call("fmi3SetFloat64", c, (U * len(vrs))(*vrs), len(vrs), (D * len(xs))(*xs), len(xs))

    def step(self, c, t, h):
        e, term, early, last = B(), B(), B(), D()
        return self.call("fmi3DoStep", c, t, h, False, C.byref(e), C.byref(term), C.byref(early), C.byref(last))


def expect(status, want, what):
    assert status == want, f"{what}: status {status}, expected {want}"


def logged(fragment=""):
    texts = [m["text"] for m in LOG if m["status"] in (ERROR, DISCARD)]
    assert texts and any(fragment in t for t in texts), f"no logged error containing '{fragment}' in {texts[-3:]}"


def in_state(f, state, interface):
    c = f.cs() if interface == "cs" else f.model_exchange()
    assert c, f"instantiate: {LOG[-3:]}"
    if state == "instantiated":
        return c
    expect(f.call("fmi3EnterInitializationMode", c, False, 0.0, 0.0, False, 0.0), OK, "enter init")
    if state == "initializationMode":
        return c
    expect(f.call("fmi3ExitInitializationMode", c), OK, "exit init")
    if state in ("stepMode", "eventMode"):
        return c
    if state == "continuousTimeMode":
        expect(f.call("fmi3EnterContinuousTimeMode", c), OK, "enter continuous-time mode")
        return c
    expect(f.call("fmi3Terminate", c), OK, "terminate")
    return c


# FMI 3.0, written out from the standard: the calls NOT allowed in each state, for an FMU
# without event mode in Co-Simulation, clocks or structural parameters.
CS_FORBIDDEN = {
    "instantiated": ["exit", "doStep", "terminate", "getFloat64", "setTime", "enterCT"],
    "initializationMode": ["enter", "doStep", "terminate", "enterCT"],
    "stepMode": ["enter", "exit", "enterEventMode", "setTime", "setStates", "enterCT", "updateDiscrete"],
    "terminated": ["enter", "exit", "doStep", "terminate", "setFloat64"],
}
ME_FORBIDDEN = {
    "instantiated": ["exit", "terminate", "getFloat64", "setTime", "setStates", "enterCT", "doStep"],
    "initializationMode": ["enter", "terminate", "setTime", "enterCT", "doStep", "completed"],
    "eventMode": ["enter", "exit", "doStep", "completed"],
    "continuousTimeMode": ["enter", "exit", "doStep", "enterCT", "updateDiscrete"],
    "terminated": ["enter", "exit", "doStep", "terminate", "setTime", "setStates", "enterCT"],
}


def forbidden_call(f, c, call):
    vr = f.vars[0]["vr"]
    ins = f.reals(causality="input") or f.reals(causality="parameter", variability="tunable") or \
        f.reals(causality="parameter")
    x = (D * max(f.nx, 1))()
    flags = [B() for _ in range(5)]
    return {
        "enter": lambda: f.call("fmi3EnterInitializationMode", c, False, 0.0, 0.0, False, 0.0),
        "exit": lambda: f.call("fmi3ExitInitializationMode", c),
        "doStep": lambda: f.step(c, 0.0, 1e-3),
        "terminate": lambda: f.call("fmi3Terminate", c),
        "getFloat64": lambda: f.get(c, [vr])[0],
        "setFloat64": lambda: f.set(c, [ins[0]["vr"]], [0.0]),
        "setTime": lambda: f.call("fmi3SetTime", c, 0.0),
        "setStates": lambda: f.call("fmi3SetContinuousStates", c, x, f.nx),
        "enterEventMode": lambda: f.call("fmi3EnterEventMode", c),
        "enterCT": lambda: f.call("fmi3EnterContinuousTimeMode", c),
        "updateDiscrete": lambda: f.call("fmi3UpdateDiscreteStates", c, *[C.byref(b) for b in flags], C.byref(D())),
        "completed": lambda: f.call("fmi3CompletedIntegratorStep", c, True, C.byref(flags[0]), C.byref(flags[1])),
    }[call]()


def cases(f):
    out = []
    add = lambda name: (lambda fn: out.append((name, fn)) or fn)
    tables = [("cs", CS_FORBIDDEN)] + ([("me", ME_FORBIDDEN)] if f.me else [])
    for interface, table in tables:
        for state, calls in table.items():
            for call in calls:
                @add(f"{interface}/{state}/{call} refused")
                def _(interface=interface, state=state, call=call):
                    c = in_state(f, state, interface)
                    expect(forbidden_call(f, c, call), ERROR, f"{call} in {state}")
                    logged()
                    f.lib.fmi3FreeInstance(c)

    @add("NULL and foreign instance pointers")
    def _():
        junk = C.c_void_p(0xDEADBEEF)
        for c in (None, junk):
            expect(f.call("fmi3ExitInitializationMode", c), ERROR, "exit")
            expect(f.step(c, 0.0, 1e-3), ERROR, "doStep")
            expect(f.get(c, [0])[0], ERROR, "get")
            f.lib.fmi3FreeInstance(c)

    @add("an FMI 2.0 instance handed to fmi3 functions, and back")
    def _():
        if not hasattr(f.lib, "fmi2Instantiate"):
            return
        f.lib.fmi2Instantiate.restype = P
        f.lib.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, P, C.c_int, C.c_int]
        c3 = in_state(f, "stepMode", "cs")
        # fmi2 entry points must not accept the FMI 3.0 instance either
        f.lib.fmi2DoStep.argtypes = [P, D, D, C.c_int]
        expect(f.lib.fmi2DoStep(c3, 0.0, 1e-3, 1), ERROR, "fmi2DoStep on an FMI 3.0 instance")
        f.lib.fmi2FreeInstance.argtypes = [P]
        f.lib.fmi2FreeInstance(c3)  # ignored: not an FMI 2.0 instance
        expect(f.step(c3, 0.0, 1e-3), OK, "the FMI 3.0 instance survived fmi2FreeInstance")
        f.lib.fmi3FreeInstance(c3)

    @add("instantiation refusals")
    def _():
        assert not f.cs(name=b""), "empty instance name"
        assert not f.cs(name=None), "NULL instance name"
        assert not f.cs(token=b"{00000000-0000-0000-0000-000000000000}"), "wrong token"
        logged("mismatch")
        assert not f.cs(event_mode=True), "eventModeUsed without event mode"
        logged("event mode")
        assert not f.lib.fmi3InstantiateScheduledExecution(b"s", f.token, f.res, False, False, None, logger,
                                                           None, None, None)
        logged("Scheduled Execution")
        c = f.lib.fmi3InstantiateCoSimulation(b"i", f.token, f.res, False, False, False, False, None, 0, None,
                                              LOGGER(), None)
        if c:  # no logger at all: the FMU must still work, silently
            f.lib.fmi3FreeInstance(c)

    @add("values: unknown references, wrong types, nValues, NaN, bounds, the independent variable")
    def _():
        c = in_state(f, "initializationMode", "cs")
        n = len(f.vars)
        expect(f.get(c, [n + 100])[0], ERROR, "unknown vr")
        expect(f.get(c, [f.vars[0]["vr"]], n_values=2)[0], ERROR, "nValues != nvr")
        logged("nValues")
        u = (C.c_uint64 * 1)()
        expect(f.call("fmi3GetUInt64", c, (U * 1)(f.reals()[0]["vr"]), 1, u, 1), ERROR, "a Float64 as UInt64")
        logged("not UInt64")
        expect(f.call("fmi3GetFloat64", c, None, 3, (D * 3)(), 3), ERROR, "NULL vr array")
        expect(f.call("fmi3GetFloat64", c, (U * 1)(0), 1, None, 1), ERROR, "NULL value array")
        expect(f.call("fmi3GetFloat64", c, (U * 1)(0), 2**62, (D * 1)(), 2**62), ERROR, "impossible length")
        settable = f.reals(causality="parameter") + f.reals(causality="input")
        for v in settable[:3]:
            for bad in (math.nan, math.inf, -math.inf):
                expect(f.set(c, [v["vr"]], [bad]), ERROR, f"{v['name']} = {bad}")
            if v["min"] is not None and float(v["min"]) > -1e300:
                expect(f.set(c, [v["vr"]], [float(v["min"]) - abs(float(v["min"])) - 1.0]), ERROR, "below min")
        time = [v for v in f.vars if v["causality"] == "independent"]
        assert len(time) == 1
        expect(f.set(c, [time[0]["vr"]], [1.0]), ERROR, "set the independent variable")
        logged("independent")
        f.lib.fmi3FreeInstance(c)

    @add("steps: bad sizes, wrong communication point, past the stop time")
    def _():
        c = f.cs()
        expect(f.call("fmi3EnterInitializationMode", c, False, 0.0, 0.0, True, 0.01), OK, "enter with stop")
        expect(f.call("fmi3ExitInitializationMode", c), OK, "exit")
        for h in (0.0, -1e-3, math.nan, math.inf):
            expect(f.step(c, 0.0, h), ERROR, f"h = {h}")
        expect(f.step(c, 5.0, 1e-3), ERROR, "communication point not the FMU's time")
        expect(f.step(c, 0.0, 0.02), ERROR, "past stopTime")
        logged("stop time")
        expect(f.step(c, 0.0, 1e-3), OK, "a good step after the refusals")
        status = f.call("fmi3DoStep", c, 1e-3, 1e-3, False, None, None, None, None)
        expect(status, ERROR, "NULL out-flags are refused")
        logged("NULL")
        expect(f.step(c, 1e-3, 1e-3), OK, "the refused step was not taken: the time is unchanged")
        f.lib.fmi3FreeInstance(c)

    @add("FMU state: NULL, foreign, corrupted bytes")
    def _():
        c = in_state(f, "stepMode", "cs")
        s = P()
        expect(f.call("fmi3GetFMUState", c, C.byref(s)), OK, "get state")
        size = S()
        expect(f.call("fmi3SerializedFMUStateSize", c, s, C.byref(size)), OK, "size")
        buf = (C.c_uint8 * size.value)()
        expect(f.call("fmi3SerializeFMUState", c, s, buf, size.value), OK, "serialize")
        expect(f.call("fmi3SerializeFMUState", c, s, buf, size.value - 1), ERROR, "short buffer")
        expect(f.call("fmi3SetFMUState", c, None), ERROR, "NULL state")
        expect(f.call("fmi3SetFMUState", c, C.c_void_p(0x1234)), ERROR, "foreign state")
        raw = bytes(buf)
        for k in range(0, len(raw), max(1, len(raw) // 64)):
            bad = bytearray(raw)
            bad[k] ^= 0xFF
            t = P()
            st = f.call("fmi3DeserializeFMUState", c, (C.c_uint8 * len(bad)).from_buffer(bad), len(bad), C.byref(t))
            if st == OK:  # a flip the format cannot see must still give a valid state
                expect(f.call("fmi3FreeFMUState", c, C.byref(t)), OK, "free")
        for cut in (0, 1, len(raw) // 2, len(raw) - 1):
            t = P()
            expect(f.call("fmi3DeserializeFMUState", c, (C.c_uint8 * max(cut, 1)).from_buffer_copy(raw[:max(cut, 1)]),
                          cut, C.byref(t)), ERROR, f"truncated to {cut}")
        expect(f.call("fmi3FreeFMUState", c, C.byref(s)), OK, "free")
        f.lib.fmi3FreeInstance(c)

    @add("unsupported functions and NULL outputs")
    def _():
        c = in_state(f, "stepMode", "cs")
        for name in ("fmi3EnterConfigurationMode", "fmi3EnterStepMode", "fmi3EvaluateDiscreteStates"):
            expect(f.call(name, c), ERROR, name)
        expect(f.call("fmi3GetClock", c, (U * 1)(0), 1, (B * 1)()), ERROR, "clocks")
        if f.derivatives:
            out = next(v for v in f.vars if v["causality"] == "output" and v["type"] == "Float64")
            known = next((v for v in f.vars if v["causality"] == "input" and v["type"] == "Float64"), None)
            d = lambda *x: (C.c_double * len(x))(*x)  # noqa: E731
            u = lambda *x: (U * len(x))(*x)  # noqa: E731
            for name in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"):
                expect(f.call(name, c, None, 0, None, 0, None, 0, None, 0), OK, f"{name}: empty")
                expect(f.call(name, c, None, 1, None, 0, None, 0, None, 0), ERROR, f"{name}: NULL unknowns")
                if known is not None:
                    ku = u(known["vr"])
                    expect(f.call(name, c, u(out["vr"]), 1, ku, 1, d(1.0), 2, d(0.0), 1), ERROR,
                           f"{name}: a wrong nSeed")
                    expect(f.call(name, c, u(out["vr"]), 1, ku, 1, d(float("inf")), 1, d(0.0), 1), ERROR,
                           f"{name}: an infinite seed")
                    expect(f.call(name, c, u(out["vr"]), 1, ku, 1, d(1.0), 1, d(0.0), 1), OK, f"{name}: good")
        else:
            expect(f.call("fmi3GetDirectionalDerivative", c, None, 0, None, 0, None, 0, None, 0), ERROR,
                   "derivatives")
        expect(f.call("fmi3GetNumberOfContinuousStates", c, None), ERROR, "NULL count")
        n = S()
        expect(f.call("fmi3GetNumberOfContinuousStates", c, C.byref(n)), OK, "state count")
        assert n.value == f.nx
        expect(f.call("fmi3SetDebugLogging", c, True, 1, (C.c_char_p * 1)(b"noSuchCategory")), ERROR, "category")
        f.lib.fmi3FreeInstance(c)

    if f.me:
        @add("Model Exchange: wrong counts, NaN states and times")
        def _():
            c = in_state(f, "continuousTimeMode", "me")
            x = (D * (f.nx + 1))()
            expect(f.call("fmi3SetContinuousStates", c, x, f.nx + 1), ERROR, "too many states")
            expect(f.call("fmi3GetContinuousStateDerivatives", c, x, f.nx + 1), ERROR, "too many derivatives")
            if f.nx:
                x[0] = math.nan
                expect(f.call("fmi3SetContinuousStates", c, x, f.nx), ERROR, "NaN state")
            expect(f.call("fmi3SetTime", c, math.nan), ERROR, "NaN time")
            x[0] = 0.0
            expect(f.call("fmi3SetContinuousStates", c, x, f.nx), OK, "good states")
            expect(f.call("fmi3GetContinuousStateDerivatives", c, x, f.nx), OK, "derivatives")
            e, t = B(), B()
            expect(f.call("fmi3CompletedIntegratorStep", c, True, None, C.byref(t)), ERROR,
                   "completedIntegratorStep with a NULL flag")
            expect(f.call("fmi3CompletedIntegratorStep", c, True, C.byref(e), C.byref(t)), OK,
                   "completedIntegratorStep")
            expect(f.call("fmi3EnterEventMode", c), OK, "event mode")
            flags = [B() for _ in range(5)]
            nt = D()
            expect(f.call("fmi3UpdateDiscreteStates", c, *[C.byref(x) for x in flags[:4]], None,
                          C.byref(nt)), ERROR, "updateDiscreteStates with a NULL flag")
            logged("NULL")
            expect(f.call("fmi3UpdateDiscreteStates", c, *[C.byref(x) for x in flags], C.byref(nt)),
                   OK, "updateDiscreteStates")
            f.lib.fmi3FreeInstance(c)

    @add("reset, double free")
    def _():
        c = in_state(f, "stepMode", "cs")
        expect(f.call("fmi3Reset", c), OK, "reset")
        expect(f.call("fmi3EnterInitializationMode", c, False, 0.0, 0.0, False, 0.0), OK, "init after reset")
        f.lib.fmi3FreeInstance(c)
        f.lib.fmi3FreeInstance(c)
        expect(f.step(c, 0.0, 1e-3), ERROR, "a freed instance")

    return out


def main():
    f = Fmu3(sys.argv[1])
    report = run_cases(f.ident, cases(f))
    shutil.rmtree(f.dir, ignore_errors=True)
    print(json.dumps(report))


if __name__ == "__main__":
    main()
