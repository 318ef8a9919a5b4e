/* The DC motor of examples/dc-motor written in C as an FMI 2.0 Co-Simulation FMU, the way the
 * Reference-FMUs are written (their framework's checks, not their code): the baseline of
 * `flexarm bench`'s per-call section, so that our export layer is timed against a C FMU of the
 * same model behind the same importer. It checks what the Reference-FMUs check on every call:
 * the instance, the state machine (a mask of allowed states per function, an Error state
 * after a failure), NULL arrays, value references, which variables may be set in which state,
 * and doStep's communication point against the FMU's time. It does not check values for NaN,
 * log through a buffer or keep FMU states: ours does the first two and offers the third.
 *
 * Model (examples/dc-motor/src/lib.rs): L di/dt = V - R i - k n w, held inputs, so the step is
 * exact: i(t+h) = i_inf + (i - i_inf) exp(-R h / L), i_inf = (V - k n w) / R; torque
 * tau = eta n k sat(i), sat clipping at the current limit. Its FMI types are in ../fmi2_types.h: no FMI headers. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../fmi2_types.h"

#define GUID "{5d1c2a40-7e0b-4f5e-9c1a-dc0000c0ffee}"
#define NVR 11
enum { V_VOLTAGE, V_RATE, V_CURRENT, V_TORQUE, V_R, V_L, V_K, V_RATIO, V_EFF, V_LIMIT, V_DER };

typedef enum {
    Instantiated = 1 << 0, InitializationMode = 1 << 1, StepComplete = 1 << 2,
    Terminated = 1 << 3, Error = 1 << 4
} State;
#define ANY_STATE (Instantiated | InitializationMode | StepComplete | Terminated | Error)

typedef struct {
    double x[NVR], time;
    State state;
    const Callbacks *cb;
    char name[64];
} Model;

static const double START[NVR] = {0, 0, 0, 0, 1.0, 0.01, 0.05, 10.0, 0.9, 2.0, 0};

static void logError(Model *m, const char *what) {
    m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s", what);
}

/* The Reference-FMUs' guard: a NULL instance, or a call in a state that does not allow it. */
static int invalidState(Model *m, const char *f, int allowed) {
    if (!m) return 1;
    if (!(m->state & allowed)) {
        m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s must not be called in the current state.", f);
        m->state = Error;
        return 1;
    }
    return 0;
}

static int nullPointer(Model *m, const char *f, const void *p) {
    if (p) return 0;
    m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s: an argument is NULL.", f);
    m->state = Error;
    return 1;
}

static void outputs(Model *m) {
    double *x = m->x, i = x[V_CURRENT], lim = x[V_LIMIT];
    double sat = i > lim ? lim : (i < -lim ? -lim : i);
    x[V_TORQUE] = x[V_EFF] * x[V_RATIO] * x[V_K] * sat;
    x[V_DER] = ((x[V_VOLTAGE] - x[V_RATE] * (x[V_K] * x[V_RATIO])) / x[V_R] - i) * (x[V_R] / x[V_L]);
}

fmi2Component fmi2Instantiate(fmi2String name, int type, fmi2String guid, fmi2String res,
                              const Callbacks *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger) return NULL;
    if (!name || !*name || type != 1 || !guid || strcmp(guid, GUID) != 0) {
        cb->logger(cb->env, name, fmi2Error, "logStatusError", "%s", "missing name, wrong type or GUID");
        return NULL;
    }
    Model *m = calloc(1, sizeof(Model));
    if (!m) return NULL;
    memcpy(m->x, START, sizeof START);
    m->cb = cb;
    m->state = Instantiated;
    strncpy(m->name, name, sizeof m->name - 1);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) {
    Model *m = c;
    (void)td; (void)tol; (void)sd; (void)t1;
    if (invalidState(m, "fmi2SetupExperiment", Instantiated)) return fmi2Error;
    m->time = t0;
    return fmi2OK;
}

/* A mode change: the guard, then the next state; leaving initialization computes the outputs. */
static fmi2Status enterState(fmi2Component c, const char *f, int allowed, State next) {
    Model *m = c;
    if (invalidState(m, f, allowed)) return fmi2Error;
    if (next == StepComplete) outputs(m);
    m->state = next;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return enterState(c, "fmi2EnterInitializationMode", Instantiated, InitializationMode);
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return enterState(c, "fmi2ExitInitializationMode", InitializationMode, StepComplete);
}
fmi2Status fmi2Terminate(fmi2Component c) { return enterState(c, "fmi2Terminate", StepComplete, Terminated); }

fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = c;
    if (invalidState(m, "fmi2Reset", ANY_STATE)) return fmi2Error;
    memcpy(m->x, START, sizeof START);
    m->time = 0;
    m->state = Instantiated;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *m = c;
    if (invalidState(m, "fmi2GetReal", InitializationMode | StepComplete | Terminated | Error)) return fmi2Error;
    if (n > 0 && (nullPointer(m, "fmi2GetReal", vr) || nullPointer(m, "fmi2GetReal", v))) return fmi2Error;
    if (m->state == InitializationMode) outputs(m);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NVR) { logError(m, "fmi2GetReal: unknown value reference"); m->state = Error; return fmi2Error; }
        v[i] = m->x[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *m = c;
    if (invalidState(m, "fmi2SetReal", Instantiated | InitializationMode | StepComplete)) return fmi2Error;
    if (n > 0 && (nullPointer(m, "fmi2SetReal", vr) || nullPointer(m, "fmi2SetReal", v))) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        fmi2ValueReference r = vr[i];
        /* Inputs and the tunable limit at any time; the state's start and the fixed
         * parameters before initialization ends; outputs and locals never. */
        int ok = r == V_VOLTAGE || r == V_RATE || r == V_LIMIT ||
                 ((r == V_CURRENT || (r >= V_R && r <= V_EFF)) && m->state != StepComplete);
        if (!ok) { logError(m, "fmi2SetReal: the variable cannot be set now"); m->state = Error; return fmi2Error; }
        m->x[r] = v[i];
    }
    if (m->state == StepComplete) outputs(m);
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Model *m = c;
    (void)noSetPrior;
    if (invalidState(m, "fmi2DoStep", StepComplete)) return fmi2Error;
    if (h <= 0) { logError(m, "fmi2DoStep: communicationStepSize must be > 0"); m->state = Error; return fmi2Error; }
    if (fabs(t - m->time) > 1e-12 * (1 + fabs(t))) {
        logError(m, "fmi2DoStep: currentCommunicationPoint is not the FMU's time");
        m->state = Error;
        return fmi2Error;
    }
    double *x = m->x, rate = x[V_R] / x[V_L];
    double i_inf = (x[V_VOLTAGE] - x[V_RATE] * (x[V_K] * x[V_RATIO])) / x[V_R];
    x[V_CURRENT] = i_inf + (x[V_CURRENT] - i_inf) * exp(-rate * h);
    outputs(m);
    m->time = t + h;
    return fmi2OK;
}

static fmi2Status none(Model *m, const char *f) {
    if (m) logError(m, f);
    return fmi2Error;
}
/* The types of which this FMU has no variables: the getter and the setter refuse any reference. */
#define NO_VARIABLES(Type, T)                                                                    \
    fmi2Status fmi2Get##Type(fmi2Component c, const fmi2ValueReference vr[], size_t n, T v[]) { \
        (void)vr; (void)v; return n ? none(c, "fmi2Get" #Type ": no " #Type " variables") : fmi2OK;        \
    }                                                                                            \
    fmi2Status fmi2Set##Type(fmi2Component c, const fmi2ValueReference vr[], size_t n, const T v[]) { \
        (void)vr; (void)v; return n ? none(c, "fmi2Set" #Type ": no " #Type " variables") : fmi2OK;        \
    }
NO_VARIABLES(Integer, fmi2Integer)
NO_VARIABLES(Boolean, fmi2Boolean)
NO_VARIABLES(String, fmi2String)
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)on; (void)n; (void)cat; return c ? fmi2OK : fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return none(c, "fmi2CancelStep: steps never run asynchronously"); }
fmi2Status fmi2GetStatus(fmi2Component c, int kind, int *value) {
    (void)kind; (void)value; return none(c, "fmi2GetStatus: not supported");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, int kind, fmi2Real *value) {
    if (!c || !value || kind != 2) return none(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime");
    *value = ((Model *)c)->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, int kind, fmi2Integer *value) {
    (void)kind; (void)value; return none(c, "fmi2GetIntegerStatus: not supported");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, int kind, fmi2Boolean *value) {
    (void)kind; (void)value; return none(c, "fmi2GetBooleanStatus: not supported");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, int kind, fmi2String *value) {
    (void)kind; (void)value; return none(c, "fmi2GetStringStatus: not supported");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return none(c, "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v; return none(c, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
}
/* canGetAndSetFMUstate and providesDirectionalDerivative are false: present, refusing. */
fmi2Status fmi2GetFMUstate(fmi2Component c, void **s) { (void)s; return none(c, "fmi2GetFMUstate: not supported"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, void *s) { (void)s; return none(c, "fmi2SetFMUstate: not supported"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, void **s) { (void)s; return none(c, "fmi2FreeFMUstate: not supported"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, void *s, size_t *n) {
    (void)s; (void)n; return none(c, "fmi2SerializedFMUstateSize: not supported");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, void *s, char *b, size_t n) {
    (void)s; (void)b; (void)n; return none(c, "fmi2SerializeFMUstate: not supported");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const char *b, size_t n, void **s) {
    (void)b; (void)n; (void)s; return none(c, "fmi2DeSerializeFMUstate: not supported");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[],
                                        size_t nz, const fmi2Real dz[], fmi2Real dv[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)dv;
    return none(c, "fmi2GetDirectionalDerivative: not supported");
}
const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }
