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
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 4) v[i] = m->steps;
        else if (vr[i] == 5 || vr[i] == 6) v[i] = m->n_in;
        else return refuse(m, "bad Integer vr");
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 5) return refuse(m, "cannot set that Integer");
        m->n_in = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == 7) v[i] = m->x > 0;
        else if (vr[i] == 8 || vr[i] == 9) v[i] = m->b_in;
        else return refuse(m, "bad Boolean vr");
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Model *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != 8 || (v[i] != 0 && v[i] != 1)) return refuse(m, "cannot set that Boolean");
        m->b_in = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no) {
    (void)no;
    Model *m = c;
    if (h <= 0 || t != t) return fmi2Error;
    m->x += m->k * m->u * h;
    m->steps += 1;
    m->time = t + h;
    return fmi2OK;
}
