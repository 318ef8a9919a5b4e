/* A minimal FMI 3.0 Co-Simulation FMU written by hand, independent of flexarm's export layer:
 * a torsional spring-damper, torque = -k * angle - d * rate, with direct feedthrough. Used by
 * tests/python/test_master.py to run a mixed FMI 2.0 / FMI 3.0 system in the flexarm master.
 * Self-contained (its own typedefs of the FMI 3.0 platform types): only the functions the
 * master calls, plus the version query. */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef const char *fmi3String;
typedef uint32_t fmi3ValueReference;
typedef int fmi3Status; /* fmi3OK = 0, fmi3Error = 3 */
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

#define TOKEN "{spring3-0000-4000-8000-000000000003}"
enum { ANGLE, RATE, TORQUE, K, D, TIME, N };

typedef struct {
    double v[N];
    int initialized;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Spring;

static fmi3Status fail(Spring *s, const char *msg) {
    if (s && s->log) s->log(s->env, 3, "logStatusError", msg);
    return 3;
}

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         bool visible, bool loggingOn, bool eventModeUsed,
                                         bool earlyReturnAllowed, const fmi3ValueReference req[],
                                         size_t nReq, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, void *intermediateUpdate) {
    (void)name; (void)resources; (void)visible; (void)loggingOn; (void)earlyReturnAllowed;
    (void)req; (void)intermediateUpdate;
    if (!token || strcmp(token, TOKEN) != 0 || eventModeUsed || nReq) return NULL;
    Spring *s = calloc(1, sizeof(Spring));
    if (!s) return NULL;
    s->v[K] = 0.2;
    s->v[D] = 0.05;
    s->env = env;
    s->log = log;
    return s;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, bool tolDef, double tol, double start,
                                       bool stopDef, double stop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    ((Spring *)c)->v[TIME] = start;
    return 0;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    ((Spring *)c)->initialized = 1;
    return 0;
}

fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return 0; }
fmi3Status fmi3Reset(fmi3Instance c) {
    Spring *s = c;
    memset(s->v, 0, sizeof s->v);
    s->v[K] = 0.2;
    s->v[D] = 0.05;
    s->initialized = 0;
    return 0;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, double v[],
                          size_t nv) {
    Spring *s = c;
    if (nv != n) return fail(s, "nValues != nValueReferences");
    s->v[TORQUE] = -s->v[K] * s->v[ANGLE] - s->v[D] * s->v[RATE];
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N) return fail(s, "unknown value reference");
        v[i] = s->v[vr[i]];
    }
    return 0;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const double v[], size_t nv) {
    Spring *s = c;
    if (nv != n) return fail(s, "nValues != nValueReferences");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == ANGLE || vr[i] == RATE || (!s->initialized && (vr[i] == K || vr[i] == D)))
            s->v[vr[i]] = v[i];
        else
            return fail(s, "not settable");
    }
    return 0;
}

static fmi3Status none(fmi3Instance c, size_t n) {
    return n ? fail(c, "this FMU has Float64 variables only") : 0;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, int32_t v[], size_t nv) { (void)vr; (void)v; (void)nv; return none(c, n); }
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const int32_t v[], size_t nv) { (void)vr; (void)v; (void)nv; return none(c, n); }
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, bool v[], size_t nv) { (void)vr; (void)v; (void)nv; return none(c, n); }
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const bool v[], size_t nv) { (void)vr; (void)v; (void)nv; return none(c, n); }

fmi3Status fmi3DoStep(fmi3Instance c, double t, double h, bool noSetPrior, bool *eventNeeded,
                      bool *terminate, bool *earlyReturn, double *lastTime) {
    Spring *s = c;
    (void)noSetPrior;
    if (h <= 0) return fail(s, "h <= 0");
    if (t < s->v[TIME] - 1e-9 || t > s->v[TIME] + 1e-9) return fail(s, "wrong communication point");
    s->v[TIME] = t + h;
    *eventNeeded = false;
    *terminate = false;
    *earlyReturn = false;
    *lastTime = t + h;
    return 0;
}
