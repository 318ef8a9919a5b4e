/* The FMI 2.0 and 3.0 calls that the hand-written event FMUs of tests/c (BouncingBall, Stair)
 * answer alike: mode changes without work, the fixed strings, freeing, the Boolean stubs, and
 * every FMI 3.0 call that forwards to its FMI 2.0 twin. Definitions, included once at the end of
 * each FMU's source, after its own `fail`, `co_simulation`, FMI 2.0 functions and
 * fmi3InstantiateModelExchange, which these call. */
const char *fmi2GetTypesPlatform(void) { return "default"; }
const char *fmi2GetVersion(void) { return "2.0"; }
void fmi2FreeInstance(void *c) { free(c); }
int fmi2SetDebugLogging(void *c, int on, size_t n, const char *const cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return 0;
}
int fmi2EnterInitializationMode(void *c) { (void)c; return 0; }
int fmi2Terminate(void *c) { (void)c; return 0; }
int fmi2GetBoolean(void *c, const uint32_t vr[], size_t n, int v[]) { (void)vr; (void)v; return n ? fail(c, "no Boolean variables") : 0; }
int fmi2SetBoolean(void *c, const uint32_t vr[], size_t n, const int v[]) { (void)vr; (void)v; return n ? fail(c, "no Boolean variables") : 0; }
int fmi2EnterEventMode(void *c) { (void)c; return 0; }
int fmi2EnterContinuousTimeMode(void *c) { (void)c; return 0; }
int fmi2CompletedIntegratorStep(void *c, int noSet, int *enter, int *stop) {
    (void)c; (void)noSet;
    *enter = 0;
    *stop = 0;
    return 0;
}
const char *fmi3GetVersion(void) { return "3.0"; }
int fmi3GetBoolean(void *c, const uint32_t vr[], size_t n, bool v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "no Boolean variables") : 0; }
int fmi3SetBoolean(void *c, const uint32_t vr[], size_t n, const bool v[], size_t nv) { (void)vr; (void)v; (void)nv; return n ? fail(c, "no Boolean variables") : 0; }
int fmi3CompletedIntegratorStep(void *c, bool noSet, bool *enter, bool *stop) {
    int e, s, status = fmi2CompletedIntegratorStep(c, noSet, &e, &s);
    *enter = e;
    *stop = s;
    return status;
}
int fmi3UpdateDiscreteStates(void *c, bool *needed, bool *term, bool *nominals, bool *values,
                             bool *timed, double *next) {
    EventInfo2 info;
    int status = fmi2NewDiscreteStates(c, &info);
    *needed = info.newDiscreteStatesNeeded;
    *term = info.terminateSimulation;
    *nominals = info.nominalsOfContinuousStatesChanged;
    *values = info.valuesOfContinuousStatesChanged;
    *timed = info.nextEventTimeDefined;
    *next = info.nextEventTime;
    return status;
}
void *fmi3InstantiateCoSimulation(const char *name, const char *token, const char *res,
                                  bool visible, bool logging, bool eventMode, bool early,
                                  const uint32_t req[], size_t nreq, void *env, Log3 log,
                                  void *update) {
    (void)early; (void)req; (void)update;
    if (eventMode || nreq) return NULL;
    return co_simulation(fmi3InstantiateModelExchange(name, token, res, visible, logging, env, log));
}
/* The FMI 3.0 calls that mean what their FMI 2.0 twins mean. */
void fmi3FreeInstance(void *c) { fmi2FreeInstance(c); }
int fmi3SetDebugLogging(void *c, bool on, size_t n, const char *const cats[]) { return fmi2SetDebugLogging(c, on, n, cats); }
int fmi3EnterInitializationMode(void *c, bool td, double tol, double t0, bool sd, double t1) { return fmi2SetupExperiment(c, td, tol, t0, sd, t1); }
int fmi3ExitInitializationMode(void *c) { return fmi2ExitInitializationMode(c); }
int fmi3Reset(void *c) { return fmi2Reset(c); }
int fmi3Terminate(void *c) { return fmi2Terminate(c); }
int fmi3EnterEventMode(void *c) { return fmi2EnterEventMode(c); }
int fmi3EnterContinuousTimeMode(void *c) { return fmi2EnterContinuousTimeMode(c); }
int fmi3SetTime(void *c, double t) { return fmi2SetTime(c, t); }
int fmi3SetContinuousStates(void *c, const double x[], size_t n) { return fmi2SetContinuousStates(c, x, n); }
int fmi3GetContinuousStates(void *c, double x[], size_t n) { return fmi2GetContinuousStates(c, x, n); }
int fmi3GetContinuousStateDerivatives(void *c, double dx[], size_t n) { return fmi2GetDerivatives(c, dx, n); }
int fmi3GetEventIndicators(void *c, double z[], size_t n) { return fmi2GetEventIndicators(c, z, n); }
int fmi3GetNominalsOfContinuousStates(void *c, double x[], size_t n) { return fmi2GetNominalsOfContinuousStates(c, x, n); }
