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

#endif
