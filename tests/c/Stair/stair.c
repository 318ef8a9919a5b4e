/* A stair as an FMU written by hand, independent of flexarm's export layer, exporting FMI 2.0
 * and FMI 3.0, Model Exchange and Co-Simulation from one binary, as the Reference-FMUs' Stair
 * behaves: an Integer output `counter`, 1 from the start, one more at every whole second (time
 * events in Model Exchange), and the simulation ended at t = 9 s (terminateSimulation in Model
 * Exchange; fmi2Discard with fmi2Terminated, or fmi3DoStep's terminateSimulation, in
 * Co-Simulation). No continuous states. Used by tests/python/test_events.py. */
#include "../event_fmu.h"

#define TOKEN "{stair-0000-4000-8000-000000000002}"
#define END 9.0
enum { COUNTER = 0, TIME = 1 };

typedef struct {
    double time;
    int counter;
    bool terminated;
    Logging log;
} Stair;

static int fail(Stair *s, const char *msg) { return s ? log_error(&s->log, msg) : 3; }

static Stair *create(const char *token, Logging log) {
    if (!token || strcmp(token, TOKEN) != 0) return NULL;
    Stair *s = calloc(1, sizeof(Stair));
    if (!s) return NULL;
    s->counter = 1;
    s->log = log;
    return s;
}

/* The event at a whole second: one step up; at the end, termination. */
static void update(Stair *s) {
    double next = floor(s->time + 1e-9) + 1.0;
    (void)next;
    s->counter = 1 + (int)floor(s->time + 1e-9);
    if (s->time >= END - 1e-9) s->terminated = true;
}

static double next_time(const Stair *s) { return floor(s->time + 1e-9) + 1.0; }

/* Co-Simulation: up to t + h, or to the end; returns whether it ended. */
static bool advance(Stair *s, double h) {
    double to = s->time + h;
    if (to >= END - 1e-9) {
        s->time = END;
        update(s);
        return true;
    }
    s->time = to;
    update(s);
    return false;
}

static int get_ints(Stair *s, const uint32_t vr[], size_t n, int v[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != COUNTER) return fail(s, "unknown value reference");
        v[i] = s->counter;
    }
    return 0;
}

/* ---- FMI 2.0 ---------------------------------------------------------------------------- */


void *fmi2Instantiate(const char *name, int type, const char *guid, const char *res,
                      const Callbacks2 *cb, int visible, int logging) {
    (void)type; (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger) return NULL;
    return create(guid, logging_to(name, cb, NULL, NULL));
}
int fmi2SetupExperiment(void *c, int td, double tol, double t0, int sd, double t1) {
    (void)td; (void)tol; (void)sd; (void)t1;
    ((Stair *)c)->time = t0;
    return 0;
}
int fmi2ExitInitializationMode(void *c) { (void)c; return 0; }
int fmi2Reset(void *c) {
    Stair *s = c;
    s->time = 0;
    s->counter = 1;
    s->terminated = false;
    return 0;
}
int fmi2GetReal(void *c, const uint32_t vr[], size_t n, double v[]) { (void)vr; (void)v; return n ? fail(c, "no Real variables") : 0; }
int fmi2SetReal(void *c, const uint32_t vr[], size_t n, const double v[]) { (void)vr; (void)v; return n ? fail(c, "no Real variables") : 0; }
int fmi2GetInteger(void *c, const uint32_t vr[], size_t n, int v[]) { return get_ints(c, vr, n, v); }
int fmi2SetInteger(void *c, const uint32_t vr[], size_t n, const int v[]) { (void)vr; (void)v; return n ? fail(c, "counter is an output") : 0; }
int fmi2DoStep(void *c, double t, double h, int noSet) {
    (void)t; (void)noSet;
    Stair *s = c;
    if (s->terminated) return fail(s, "the simulation has ended");
    return advance(s, h) ? 2 /* fmi2Discard: fmi2Terminated is true */ : 0;
}
int fmi2GetBooleanStatus(void *c, int kind, int *v) {
    if (kind != 3 /* fmi2Terminated */) return 2;
    *v = ((Stair *)c)->terminated;
    return 0;
}
int fmi2GetRealStatus(void *c, int kind, double *v) {
    if (kind != 2 /* fmi2LastSuccessfulTime */) return 2;
    *v = ((Stair *)c)->time;
    return 0;
}
int fmi2NewDiscreteStates(void *c, EventInfo2 *info) {
    Stair *s = c;
    update(s);
    memset(info, 0, sizeof *info);
    info->terminateSimulation = s->terminated;
    info->nextEventTimeDefined = !s->terminated;
    info->nextEventTime = next_time(s);
    return 0;
}
int fmi2SetTime(void *c, double t) { ((Stair *)c)->time = t; return 0; }
int fmi2SetContinuousStates(void *c, const double x[], size_t n) { (void)x; return n ? fail(c, "no states") : 0; }
int fmi2GetContinuousStates(void *c, double x[], size_t n) { (void)x; return n ? fail(c, "no states") : 0; }
int fmi2GetDerivatives(void *c, double dx[], size_t n) { (void)dx; return n ? fail(c, "no states") : 0; }
int fmi2GetEventIndicators(void *c, double z[], size_t n) { (void)z; return n ? fail(c, "no indicators") : 0; }
int fmi2GetNominalsOfContinuousStates(void *c, double x[], size_t n) { (void)x; return n ? fail(c, "no states") : 0; }

/* ---- FMI 3.0 ---------------------------------------------------------------------------- */


void *fmi3InstantiateModelExchange(const char *name, const char *token, const char *res,
                                   bool visible, bool logging, void *env, Log3 log) {
    (void)res; (void)visible; (void)logging;
    return create(token, logging_to(name, NULL, log, env));
}
/* FMI 3.0 Co-Simulation: the Model Exchange instance (its steps are the same). */
static void *co_simulation(void *c) { return c; }
int fmi3GetFloat64(void *c, const uint32_t vr[], size_t n, double v[], size_t nv) {
    (void)nv;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != TIME) return fail(c, "unknown value reference");
        v[i] = ((Stair *)c)->time;
    }
    return 0;
}
int fmi3SetFloat64(void *c, const uint32_t vr[], size_t n, const double v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "no Float64 inputs") : 0; }
int fmi3GetInt32(void *c, const uint32_t vr[], size_t n, int v[], size_t nv) { (void)nv; return get_ints(c, vr, n, v); }
int fmi3SetInt32(void *c, const uint32_t vr[], size_t n, const int v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "counter is an output") : 0; }
int fmi3DoStep(void *c, double t, double h, bool noSet, bool *event, bool *term, bool *early,
               double *last) {
    (void)t; (void)noSet;
    Stair *s = c;
    if (!event || !term || !early || !last) return fail(s, "NULL output");
    if (s->terminated) return fail(s, "the simulation has ended");
    *term = advance(s, h);
    *event = false;
    *early = false;
    *last = s->time;
    return 0;
}
int fmi3GetNumberOfEventIndicators(void *c, size_t *n) { (void)c; *n = 0; return 0; }
int fmi3GetNumberOfContinuousStates(void *c, size_t *n) { (void)c; *n = 0; return 0; }

/* The calls both event FMUs answer alike. */
#include "../event_fmu_calls.h"
