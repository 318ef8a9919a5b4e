/* A minimal FMI 2.0 Co-Simulation FMU written independently of flexarm's exporter, used to
 * check that the flexarm master runs FMUs other tools make: x' = k u (exact for inputs held
 * over the step), output y = x, direct-feedthrough output z = k u; Integer and Boolean
 * variables for the master's exchange of those types: steps (steps taken), nEcho = nIn,
 * positive = (y > 0), bEcho = bIn. Its FMI types are in ../fmi2_types.h, so that it needs no FMI headers. */
#include <stdlib.h>
#include <string.h>

#include "../fmi2_types.h"

typedef struct { double x, u, k, time; int steps, n_in, b_in; const Callbacks *cb; char name[64]; } Model;

#define GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"

fmi2Component fmi2Instantiate(fmi2String name, int type, fmi2String guid, fmi2String res,
                              const Callbacks *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger) return NULL;
    if (type != 1 || !guid || strcmp(guid, GUID) != 0) {
        cb->logger(cb->env, name, fmi2Error, "logStatusError", "%s", "wrong type or GUID");
        return NULL;
    }
    Model *m = calloc(1, sizeof(Model));
    m->k = 1.0;
    m->cb = cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    return m;
}
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) {
    (void)td; (void)tol; (void)sd; (void)t1; ((Model *)c)->time = t0; return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = c; m->x = 0; m->u = 0; m->k = 1; m->steps = 0; m->n_in = 0; m->b_in = 0; return fmi2OK;
}

static double *slot(Model *m, fmi2ValueReference vr) {
    switch (vr) { case 0: return &m->u; case 1: return &m->x; case 3: return &m->k; default: return NULL; }
}
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 2) { v[i] = m->k * m->u; continue; }
        double *p = slot(m, vr[i]);
        if (!p) { m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s", "bad vr"); return fmi2Error; }
        v[i] = *p;
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        double *p = (vr[i] == 0 || vr[i] == 3) ? slot(m, vr[i]) : NULL;
        if (!p) { m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s", "cannot set"); return fmi2Error; }
        *p = v[i];
    }
    return fmi2OK;
}
static fmi2Status refuse(Model *m, const char *what) {
    m->cb->logger(m->cb->env, m->name, fmi2Error, "logStatusError", "%s", what);
    return fmi2Error;
}
/* The Integer variables from vr 4 (steps, nIn, nEcho = nIn) and the Boolean ones from vr 7
 * (positive = y > 0, bIn, bEcho = bIn): each type's three values, its input the second. */
static void discrete(const Model *m, fmi2ValueReference first, int out[3]) {
    out[0] = first == 4 ? m->steps : m->x > 0;
    out[1] = out[2] = first == 4 ? m->n_in : m->b_in;
}
static fmi2Status get_discrete(Model *m, fmi2ValueReference first, const fmi2ValueReference vr[], size_t n, int v[]) {
    int values[3];
    discrete(m, first, values);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < first || vr[i] > first + 2) return refuse(m, "bad vr");
        v[i] = values[vr[i] - first];
    }
    return fmi2OK;
}
/* Only the input is settable; a Boolean is 0 or 1. */
static fmi2Status set_discrete(Model *m, fmi2ValueReference first, const fmi2ValueReference vr[], size_t n, const int v[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != first + 1 || (first == 7 && v[i] != 0 && v[i] != 1)) return refuse(m, "cannot set that variable");
        *(first == 4 ? &m->n_in : &m->b_in) = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { return get_discrete(c, 4, vr, n, v); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { return set_discrete(c, 4, vr, n, v); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { return get_discrete(c, 7, vr, n, v); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { return set_discrete(c, 7, vr, n, v); }
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no) {
    (void)no;
    Model *m = c;
    if (h <= 0 || t != t) return fmi2Error;
    m->x += m->k * m->u * h;
    m->steps += 1;
    m->time = t + h;
    return fmi2OK;
}
