/* What the hand-written event FMUs of tests/c (BouncingBall, Stair) declare alike: the standard
 * headers they use and the FMI 2.0 / 3.0 callback and event-info types, declared here rather
 * than taken from the FMI headers (the FMUs stay independent of any FMI library). */
#ifndef EVENT_FMU_H
#define EVENT_FMU_H
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *alloc, *free, *step;
    void *env;
} Callbacks2;

typedef struct {
    int newDiscreteStatesNeeded, terminateSimulation, nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged, nextEventTimeDefined;
    double nextEventTime;
} EventInfo2;

typedef void (*Log3)(void *, int, const char *, const char *);

/* Where an instance logs: FMI 2.0's callback or FMI 3.0's (the other NULL), its environment and
 * the instance name. */
typedef struct {
    void (*log2)(void *, const char *, int, const char *, const char *, ...);
    Log3 log3;
    void *env;
    char name[64];
} Logging;

static inline Logging logging_to(const char *name, const Callbacks2 *cb2, Log3 log3, void *env) {
    Logging l = {cb2 ? cb2->logger : NULL, log3, cb2 ? cb2->env : env, {0}};
    strncpy(l.name, name ? name : "", sizeof l.name - 1);
    return l;
}

/* An error message through whichever logger the instance has; returns Error (3). */
static inline int log_error(const Logging *l, const char *msg) {
    if (l->log2) l->log2(l->env, l->name, 3, "logStatusError", "%s", msg);
    if (l->log3) l->log3(l->env, 3, "logStatusError", msg);
    return 3;
}

#endif
