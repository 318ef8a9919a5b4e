/* An FMI 2.0 Co-Simulation FMU that fails on purpose, for the master's isolation tests
 * (docs/robustness.md): y integrates u (x' = u) until the step that starts at faultTime, where
 * it does what `fault` says: 0 nothing, 1 dereferences NULL (SIGSEGV), 2 calls abort()
 * (SIGABRT), 3 never returns (a hang), 4 returns fmi2Error with a logged message. */
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../fmi2_types.h"

typedef struct { double x, u, fault_time; int fault; const Callbacks *cb; char name[64]; } Model;

#define GUID "{5d0c5f1e-0b4a-4a39-9d3e-f4a17c0de001}"

/* Read through a volatile pointer, so that the compiler cannot see the NULL and turn the
 * store into a trap of its own. */
static int *volatile nowhere = NULL;

fmi2Component fmi2Instantiate(fmi2String name, int type, fmi2String guid, fmi2String res,
                              const Callbacks *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger || type != 1 || !guid || strcmp(guid, GUID) != 0) return NULL;
    Model *m = calloc(1, sizeof(Model));
    m->fault_time = 0.5;
    m->u = 1;
    m->cb = cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) {
    (void)c; (void)td; (void)tol; (void)t0; (void)sd; (void)t1; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { Model *m = c; m->x = 0; m->u = 1; m->fault = 0; m->fault_time = 0.5; return fmi2OK; }

static double *real(Model *m, fmi2ValueReference vr) {
    switch (vr) { case 0: return &m->u; case 1: return &m->x; case 2: return &m->fault_time; default: return NULL; }
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    for (size_t i = 0; i < n; i++) { double *p = real(c, vr[i]); if (!p) return fmi2Error; v[i] = *p; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    for (size_t i = 0; i < n; i++) { double *p = vr[i] == 1 ? NULL : real(c, vr[i]); if (!p) return fmi2Error; *p = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 3) return fmi2Error; v[i] = ((Model *)c)->fault; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    for (size_t i = 0; i < n; i++) { if (vr[i] != 3) return fmi2Error; ((Model *)c)->fault = v[i]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v; return n == 0 ? fmi2OK : fmi2Error;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no) {
    (void)no;
    Model *m = c;
    if (t + 0.5 * h >= m->fault_time) {
        switch (m->fault) {
        case 1: *nowhere = 1; break;
        case 2: abort();
        case 3: for (;;) pause();
        case 4:
            m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s", "the fault asked for");
            return fmi2Error;
        default: break;
        }
    }
    m->x += m->u * h;
    return fmi2OK;
}
