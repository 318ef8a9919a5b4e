/* A bouncing ball as an FMU written by hand, independent of flexarm's export layer, exporting
 * FMI 2.0 and FMI 3.0, Model Exchange and Co-Simulation from one binary (the names differ), as
 * the Reference-FMUs' BouncingBall behaves: h' = v, v' = g; when the ball reaches the floor
 * (event indicator h) its velocity is reversed and scaled by e; once a rebound is slower than
 * v_min it rests. Co-Simulation integrates the same motion exactly (the flight between impacts
 * is a parabola), so that both interfaces can be checked against the analytic solution.
 * Used by tests/python/test_events.py. Its types and the calls it shares with Stair are in
 * ../event_fmu.h and ../event_fmu_calls.h: no FMI headers needed. */
#include "../event_fmu.h"
#include <float.h>

#define TOKEN "{bouncing-ball-0000-4000-8000-000000000001}"
/* Value references: the same in both versions; FMI 3.0's time is TIME. */
enum { H, DER_H, V, DER_V, G, E, V_MIN, TIME, NREAL };

typedef struct {
    double r[NREAL];
    bool cs, resting, terminated;
    Logging log;
} Ball;

static void start_values(Ball *b) {
    memset(b->r, 0, sizeof b->r);
    b->r[H] = 1.0;
    b->r[G] = -9.81;
    b->r[E] = 0.7;
    b->r[V_MIN] = 0.1;
    b->resting = false;
    b->terminated = false;
}

static int fail(Ball *b, const char *msg) { return b ? log_error(&b->log, msg) : 3; }

static void derivatives(Ball *b) {
    b->r[DER_H] = b->resting ? 0.0 : b->r[V];
    b->r[DER_V] = b->resting ? 0.0 : b->r[G];
}

/* The impact: reversed, scaled, or at rest. */
static void bounce(Ball *b) {
    b->r[H] = DBL_MIN; /* just above the floor, so that the indicator does not cross again */
    b->r[V] = -b->r[E] * b->r[V];
    if (b->r[V] < b->r[V_MIN]) {
        b->r[H] = 0.0;
        b->r[V] = 0.0;
        b->resting = true;
    }
    derivatives(b);
}

static double indicator(const Ball *b) { return b->resting ? 1.0 : b->r[H]; }

/* Co-Simulation: the exact motion from t over dt, impacts included. */
static void advance(Ball *b, double dt) {
    double left = dt;
    while (left > 0 && !b->resting) {
        double h = b->r[H], v = b->r[V], g = b->r[G];
        /* h + v s + g s^2 / 2 = 0, g < 0: the positive root. */
        double s = (-v - sqrt(v * v - 2.0 * g * h)) / g;
        if (!(s > 0) || s > left) {
            b->r[H] = h + v * left + 0.5 * g * left * left;
            b->r[V] = v + g * left;
            break;
        }
        b->r[H] = 0.0;
        b->r[V] = v + g * s;
        left -= s;
        bounce(b);
    }
    b->r[TIME] += dt;
    derivatives(b);
}

static Ball *create(const char *token, bool cs, Logging log) {
    if (!token || strcmp(token, TOKEN) != 0) return NULL;
    Ball *b = calloc(1, sizeof(Ball));
    if (!b) return NULL;
    start_values(b);
    b->cs = cs;
    b->log = log;
    derivatives(b);
    return b;
}

static int get_reals(Ball *b, const uint32_t vr[], size_t n, double v[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NREAL) return fail(b, "unknown value reference");
        v[i] = b->r[vr[i]];
    }
    return 0;
}

static int set_reals(Ball *b, const uint32_t vr[], size_t n, const double v[]) {
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != G && vr[i] != E && vr[i] != V_MIN && vr[i] != H && vr[i] != V)
            return fail(b, "not settable");
        b->r[vr[i]] = v[i];
    }
    derivatives(b);
    return 0;
}

/* ---- FMI 2.0 ---------------------------------------------------------------------------- */


void *fmi2Instantiate(const char *name, int type, const char *guid, const char *res,
                      const Callbacks2 *cb, int visible, int logging) {
    (void)res; (void)visible; (void)logging;
    if (!cb || !cb->logger) return NULL;
    Logging log = logging_to(name, cb, NULL, NULL);
    Ball *b = create(guid, type == 1, log);
    if (!b) log_error(&log, "wrong GUID");
    return b;
}
int fmi2SetupExperiment(void *c, int td, double tol, double t0, int sd, double t1) {
    (void)td; (void)tol; (void)sd; (void)t1;
    ((Ball *)c)->r[TIME] = t0;
    return 0;
}
int fmi2ExitInitializationMode(void *c) { derivatives(c); return 0; }
int fmi2Reset(void *c) { start_values(c); derivatives(c); return 0; }
int fmi2GetReal(void *c, const uint32_t vr[], size_t n, double v[]) { return get_reals(c, vr, n, v); }
int fmi2SetReal(void *c, const uint32_t vr[], size_t n, const double v[]) { return set_reals(c, vr, n, v); }
int fmi2GetInteger(void *c, const uint32_t vr[], size_t n, int v[]) { (void)vr; (void)v; return n ? fail(c, "no Integer variables") : 0; }
int fmi2SetInteger(void *c, const uint32_t vr[], size_t n, const int v[]) { (void)vr; (void)v; return n ? fail(c, "no Integer variables") : 0; }
int fmi2DoStep(void *c, double t, double h, int noSet) {
    (void)t; (void)noSet;
    advance(c, h);
    return 0;
}
int fmi2GetBooleanStatus(void *c, int kind, int *v) { (void)c; (void)kind; *v = 0; return 0; }
int fmi2GetRealStatus(void *c, int kind, double *v) { (void)kind; *v = ((Ball *)c)->r[TIME]; return 0; }
int fmi2NewDiscreteStates(void *c, EventInfo2 *info) {
    Ball *b = c;
    memset(info, 0, sizeof *info);
    if (!b->resting && b->r[H] <= 0 && b->r[V] < 0) {
        bounce(b);
        info->valuesOfContinuousStatesChanged = 1;
    }
    return 0;
}
int fmi2SetTime(void *c, double t) { ((Ball *)c)->r[TIME] = t; return 0; }
int fmi2SetContinuousStates(void *c, const double x[], size_t n) {
    Ball *b = c;
    if (n != 2) return fail(b, "2 states");
    b->r[H] = x[0];
    b->r[V] = x[1];
    derivatives(b);
    return 0;
}
int fmi2GetContinuousStates(void *c, double x[], size_t n) {
    Ball *b = c;
    if (n != 2) return fail(b, "2 states");
    x[0] = b->r[H];
    x[1] = b->r[V];
    return 0;
}
int fmi2GetDerivatives(void *c, double dx[], size_t n) {
    Ball *b = c;
    if (n != 2) return fail(b, "2 derivatives");
    derivatives(b);
    dx[0] = b->r[DER_H];
    dx[1] = b->r[DER_V];
    return 0;
}
int fmi2GetEventIndicators(void *c, double z[], size_t n) {
    if (n != 1) return fail(c, "1 event indicator");
    z[0] = indicator(c);
    return 0;
}
int fmi2GetNominalsOfContinuousStates(void *c, double x[], size_t n) {
    (void)c;
    for (size_t i = 0; i < n; i++) x[i] = 1.0;
    return 0;
}

/* ---- FMI 3.0 ---------------------------------------------------------------------------- */


void *fmi3InstantiateModelExchange(const char *name, const char *token, const char *res,
                                   bool visible, bool logging, void *env, Log3 log) {
    (void)res; (void)visible; (void)logging;
    return create(token, false, logging_to(name, NULL, log, env));
}
/* FMI 3.0 Co-Simulation: a Model Exchange instance that integrates itself in fmi3DoStep. */
static void *co_simulation(void *c) {
    if (c) ((Ball *)c)->cs = true;
    return c;
}
int fmi3GetFloat64(void *c, const uint32_t vr[], size_t n, double v[], size_t nv) {
    return nv != n ? fail(c, "nValues") : get_reals(c, vr, n, v);
}
int fmi3SetFloat64(void *c, const uint32_t vr[], size_t n, const double v[], size_t nv) {
    return nv != n ? fail(c, "nValues") : set_reals(c, vr, n, v);
}
int fmi3GetInt32(void *c, const uint32_t vr[], size_t n, int v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "no Int32 variables") : 0; }
int fmi3SetInt32(void *c, const uint32_t vr[], size_t n, const int v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "no Int32 variables") : 0; }
int fmi3DoStep(void *c, double t, double h, bool noSet, bool *event, bool *term, bool *early,
               double *last) {
    (void)t; (void)noSet;
    if (!event || !term || !early || !last) return fail(c, "NULL output");
    advance(c, h);
    *event = false;
    *term = false;
    *early = false;
    *last = ((Ball *)c)->r[TIME];
    return 0;
}
int fmi3GetNumberOfEventIndicators(void *c, size_t *n) { (void)c; *n = 1; return 0; }
int fmi3GetNumberOfContinuousStates(void *c, size_t *n) { (void)c; *n = 2; return 0; }

/* The calls both event FMUs answer alike. */
#include "../event_fmu_calls.h"
