/* A minimal FMI 2.0 and FMI 3.0 Co-Simulation importer, the same source built for Linux (gcc, dlopen) and
 * for Windows (mingw-w64, LoadLibrary; run under wine64 in CI). It runs a plan written by
 * tests/python/test_platforms.py and prints every recorded value with 17 significant digits, so
 * that the two builds' outputs can be compared bit for bit. It is also a strict importer
 * (tests/python/test_strict_importer.py): any status but OK from any call ends the run with
 * exit status 3, as OMSimulator's Co-Simulation stepping does; warnings the FMUs log are
 * printed on stderr ("importer: warning from NAME: ...") whatever IMPORTER_VERBOSE says.
 *
 * Plan lines (whitespace separated):
 *   fmu NAME LIBRARY GUID RESOURCE_URI   load the library, instantiate NAME (CS)
 *   fmu3 NAME LIBRARY TOKEN RESOURCE_DIR the same through the FMI 3.0 functions (a resource
 *                                        path, not a URI); every other line works on both
 *   set NAME VR VALUE                    fmi2SetReal before initialisation
 *   seti NAME VR VALUE                   fmi2SetInteger (fmi3SetInt32)
 *   setb NAME VR VALUE                   fmi2SetBoolean (fmi3SetBoolean), VALUE 0 or 1
 *   init                                 setup (start 0, no stop) and enter, every FMU; the
 *                                        links declared so far; exit, every FMU
 *   link SRC VR DST VR                   copy SRC's output to DST's input before each step
 *                                        (all links, as many passes as there are FMUs: a
 *                                        chain of direct feedthrough settles, as in a Jacobi
 *                                        master that propagates outputs at t_k)
 *   input NAME VR A W                    set NAME's input VR to A x / (1 + x^2), x = W t, before
 *                                        each step (rational: the same bits on every libm)
 *   record NAME VR                       a column of the output
 *   run H STEPS [EVERY]                  each step: links, inputs, every FMU steps; then,
 *                                        every EVERY-th step (default 1), one row: time and
 *                                        the recorded values
 *   robust NAME LIBRARY GUID URI         the C-ABI robustness subset on one FMU
 *   robust3 NAME LIBRARY TOKEN DIR       its FMI 3.0 counterpart
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE lib_t;
static lib_t lib_open(const char *p) { return LoadLibraryA(p); }
static void *lib_sym(lib_t l, const char *s) { return (void *)GetProcAddress(l, s); }
#else
#include <dlfcn.h>
typedef void *lib_t;
static lib_t lib_open(const char *p) { return dlopen(p, RTLD_NOW | RTLD_LOCAL); }
static void *lib_sym(lib_t l, const char *s) { return dlsym(l, s); }
#endif

/* The FMI 2.0 types this importer needs (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef int fmi2Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, 5 Pending */
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*Call)(fmi2Component);
typedef fmi2Status (*RealIO)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*IntIO)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);

/* The FMI 3.0 functions this importer needs (fmi3FunctionTypes.h); fmi3Boolean is C's bool. */
typedef unsigned char fmi3Boolean;
typedef void (*fmi3LogMessage)(void *, int, const char *, const char *);
typedef void *(*Instantiate3)(const char *, const char *, const char *, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                              fmi3Boolean, const unsigned *, size_t, void *, fmi3LogMessage, void *);
typedef int (*Enter3)(void *, fmi3Boolean, double, double, fmi3Boolean, double);
typedef int (*RealIO3)(void *, const unsigned *, size_t, double *, size_t);
typedef int (*IntIO3)(void *, const unsigned *, size_t, const int *, size_t);
typedef int (*BoolIO3)(void *, const unsigned *, size_t, const fmi3Boolean *, size_t);
typedef int (*DoStep3)(void *, double, double, fmi3Boolean, fmi3Boolean *, fmi3Boolean *, fmi3Boolean *, double *);

typedef struct {
    char name[64];
    lib_t lib;
    int v3; /* driven through the fmi3 functions */
    Instantiate instantiate;
    FreeInstance free_instance;
    SetupExperiment setup;
    Call enter, exit_init, terminate;
    RealIO get, set;
    IntIO seti, setb;
    DoStep step;
    Instantiate3 instantiate3;
    Enter3 enter3;
    RealIO3 get3, set3;
    IntIO3 seti3;
    BoolIO3 setb3;
    DoStep3 step3;
    fmi2Component c;
} Fmu;

static int errors_logged = 0, bad_format = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category, fmi2String format, ...) {
    (void)env;
    (void)category;
    if (status >= 2) errors_logged++;
    if (!format || strcmp(format, "%s") != 0) bad_format++;
    va_list ap;
    va_start(ap, format);
    if (status == 1 || getenv("IMPORTER_VERBOSE")) {
        if (status == 1) fprintf(stderr, "importer: warning from %s: ", name ? name : "(null)");
        vfprintf(stderr, format ? format : "(null)", ap);
        fputc('\n', stderr);
    }
    va_end(ap);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void die(const char *what, const char *detail) {
    fprintf(stderr, "importer: %s %s\n", what, detail ? detail : "");
    exit(2);
}

static int errors3 = 0;
/* The instance environment is its Fmu's name (instantiate_cs passes it). */
static void logger3(void *env, int status, const char *category, const char *message) {
    (void)category;
    if (status >= 2) errors3++;
    if (status == 1) fprintf(stderr, "importer: warning from %s: ", env ? (const char *)env : "(null)");
    if (status == 1 || getenv("IMPORTER_VERBOSE")) fprintf(stderr, "%s\n", message ? message : "(null)");
}

/* The function `name` of f's library (NULL for no name); a missing one ends the run. */
static void *symbol(const Fmu *f, const char *name) {
    if (!name) return NULL;
    void *p = lib_sym(f->lib, name);
    if (!p) die("missing symbol", name);
    return p;
}

static void load(Fmu *f, const char *name, const char *path, int v3) {
    memset(f, 0, sizeof *f);
    snprintf(f->name, sizeof f->name, "%s", name);
    f->v3 = v3;
    f->lib = lib_open(path);
    if (!f->lib) die("cannot load", path);
    /* Each function by its FMI 2.0 and its FMI 3.0 name (NULL: not in that version), loaded
     * for the version asked for; the other version's stay NULL. */
#define SYM(field, type, name2, name3) f->field = (type)symbol(f, v3 ? name3 : name2);
    SYM(instantiate, Instantiate, "fmi2Instantiate", NULL)
    SYM(instantiate3, Instantiate3, NULL, "fmi3InstantiateCoSimulation")
    SYM(setup, SetupExperiment, "fmi2SetupExperiment", NULL)
    SYM(enter, Call, "fmi2EnterInitializationMode", NULL)
    SYM(enter3, Enter3, NULL, "fmi3EnterInitializationMode")
    SYM(exit_init, Call, "fmi2ExitInitializationMode", "fmi3ExitInitializationMode")
    SYM(terminate, Call, "fmi2Terminate", "fmi3Terminate")
    SYM(free_instance, FreeInstance, "fmi2FreeInstance", "fmi3FreeInstance")
    SYM(get, RealIO, "fmi2GetReal", NULL)
    SYM(get3, RealIO3, NULL, "fmi3GetFloat64")
    SYM(set, RealIO, "fmi2SetReal", NULL)
    SYM(set3, RealIO3, NULL, "fmi3SetFloat64")
    SYM(seti, IntIO, "fmi2SetInteger", NULL)
    SYM(seti3, IntIO3, NULL, "fmi3SetInt32")
    SYM(setb, IntIO, "fmi2SetBoolean", NULL)
    SYM(setb3, BoolIO3, NULL, "fmi3SetBoolean")
    SYM(step, DoStep, "fmi2DoStep", NULL)
    SYM(step3, DoStep3, NULL, "fmi3DoStep")
#undef SYM
}

/* The calls of both versions, so that a plan runs unchanged on either. */
static void *instantiate_cs(Fmu *f, const char *name, const char *token, const char *res) {
    return f->v3 ? f->instantiate3(name, token, res, 0, 0, 0, 0, NULL, 0, f->name, logger3, NULL)
                 : f->instantiate(name, 1, token, res, &callbacks, 0, 0);
}
static int get_real(Fmu *f, fmi2ValueReference *vr, double *v) {
    return f->v3 ? f->get3(f->c, vr, 1, v, 1) : f->get(f->c, vr, 1, v);
}
static int set_real(Fmu *f, fmi2ValueReference *vr, double *v) {
    return f->v3 ? f->set3(f->c, vr, 1, v, 1) : f->set(f->c, vr, 1, v);
}
static int set_integer(Fmu *f, fmi2ValueReference *vr, int v) {
    return f->v3 ? f->seti3(f->c, vr, 1, &v, 1) : f->seti(f->c, vr, 1, &v);
}
static int set_boolean(Fmu *f, fmi2ValueReference *vr, int v) {
    fmi3Boolean b = v != 0;
    return f->v3 ? f->setb3(f->c, vr, 1, &b, 1) : f->setb(f->c, vr, 1, &v);
}
static int do_step(Fmu *f, double t, double h) {
    fmi3Boolean event, term, early;
    double last;
    return f->v3 ? f->step3(f->c, t, h, 1, &event, &term, &early, &last) : f->step(f->c, t, h, 1);
}

static void check(fmi2Status s, const char *what, const Fmu *f) {
    if (s != 0) {
        fprintf(stderr, "importer: %s of %s returned %d\n", what, f->name, s);
        exit(3);
    }
}

/* enterInitializationMode of either version (FMI 3.0's with start time 0 and no stop time). */
static int enter_init(Fmu *f) { return f->v3 ? f->enter3(f->c, 0, 0.0, 0.0, 0, 0.0) : f->enter(f->c); }
/* Setup (FMI 2.0) and enter initialization: start time 0, no stop time. */
static void enter_initialisation(Fmu *f) {
    if (!f->v3) check(f->setup(f->c, 0, 0.0, 0.0, 0, 0.0), "setup", f);
    check(enter_init(f), "enter", f);
}
/* Setup, enter and exit initialization. */
static void initialise(Fmu *f) {
    enter_initialisation(f);
    check(f->exit_init(f->c), "exit", f);
}

#define MAX 16
static Fmu fmus[MAX];
static int nfmus = 0;
static struct { int src, dst; fmi2ValueReference svr, dvr; } links[64];
static int nlinks = 0;
static struct { int fmu; fmi2ValueReference vr; double a, w; } inputs[16];
static int ninputs = 0;
static struct { int fmu; fmi2ValueReference vr; } records[64];
static int nrecords = 0;

static int find(const char *name) {
    for (int i = 0; i < nfmus; i++)
        if (strcmp(fmus[i].name, name) == 0) return i;
    die("no FMU named", name);
    return -1;
}

/* Every link's source output to its destination input, in as many passes as there are FMUs. */
static void propagate(void) {
    for (int pass = 0; pass < nfmus; pass++)
        for (int i = 0; i < nlinks; i++) {
            double v;
            Fmu *s = &fmus[links[i].src], *dst = &fmus[links[i].dst];
            check(get_real(s, &links[i].svr, &v), "get", s);
            check(set_real(dst, &links[i].dvr, &v), "set", dst);
        }
}

/* --- the robustness subset ------------------------------------------------------------- */

static int failures = 0, cases = 0;

static void expect(int ok, const char *what) {
    cases++;
    if (!ok) {
        failures++;
        printf("FAIL %s\n", what);
    }
}

/* The checks both versions share, on the instantiated f->c: wrong states, NULL instances, an
 * unknown reference, bad steps, a good step, calls after terminate; the instance freed. */
static void robust_states(Fmu *f) {
    fmi2ValueReference vr = 0, unknown = 1000000;
    double x = 0;
    expect(do_step(f, 0.0, 1e-3) == 3, "doStep before initialisation: Error (wrong state)");
    expect(f->exit_init(f->c) == 3, "exitInitializationMode before enter: Error");
    Fmu null = *f;
    null.c = NULL;
    expect(do_step(&null, 0.0, 1e-3) == 3, "doStep on NULL: Error");
    expect(get_real(&null, &vr, &x) == 3, "get on NULL: Error");
    initialise(f);
    expect(get_real(f, &unknown, &x) == 3, "get of an unknown reference: Error");
    expect(do_step(f, 0.0, 0.0) == 3, "doStep with h = 0: Error");
    expect(do_step(f, 0.0, -1e-3) == 3, "doStep with h < 0: Error");
    expect(do_step(f, 0.0, NAN) == 3, "doStep with h = NaN: Error");
    expect(do_step(f, 5.0, 1e-3) == 3, "doStep at a wrong communication point: Error");
    expect(do_step(f, 0.0, 1e-3) == 0, "a good step after the refused ones");
    expect(enter_init(f) == 3, "enterInitializationMode while stepping: Error");
    expect(f->terminate(f->c) == 0, "terminate");
    expect(do_step(f, 1e-3, 1e-3) == 3, "doStep after terminate: Error");
    f->free_instance(f->c);
    f->free_instance(NULL);
}

/* FMI 2.0: refusals at instantiation and of NULL arrays, then the shared checks. */
static void robust(const char *name, const char *path, const char *guid, const char *uri) {
    Fmu f;
    load(&f, name, path, 0);
    expect(f.instantiate(NULL, 1, guid, uri, &callbacks, 0, 0) == NULL, "NULL instance name refused");
    expect(f.instantiate("x", 1, guid, uri, NULL, 0, 0) == NULL, "NULL callbacks refused");
    expect(f.instantiate("x", 1, "{not-the-guid}", uri, &callbacks, 0, 0) == NULL, "wrong GUID refused");
    /* Model Exchange: whatever the answer, the process lives (a crash fails the test). */
    fmi2Component me = f.instantiate("x", 0, guid, uri, &callbacks, 0, 0);
    if (me) f.free_instance(me);
    f.c = f.instantiate("robust", 1, guid, uri, &callbacks, 0, 0);
    expect(f.c != NULL, "instantiate with the drive-letter resource URI");
    if (!f.c) return;
    fmi2ValueReference vr = 0;
    fmi2Real x = 0;
    expect(f.set(f.c, NULL, 1, &x) == 3, "setReal with a NULL reference array: fmi2Error");
    expect(f.set(f.c, &vr, 1, NULL) == 3, "setReal with a NULL value array: fmi2Error");
    robust_states(&f);
    expect(errors_logged > 0, "errors were logged through the callback");
    expect(bad_format == 0, "every message was passed with \"%s\" as format");
    printf("robust %s: %d cases, %d failed, %d errors logged\n", name, cases, failures, errors_logged);
}

/* The FMI 3.0 counterpart: refusals at instantiation and of inconsistent counts, then the shared checks. */
static void robust3(const char *name, const char *path, const char *token, const char *dir) {
    Fmu f;
    load(&f, name, path, 1);
    expect(f.instantiate3(NULL, token, dir, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL) == NULL, "NULL name refused");
    expect(f.instantiate3("x", "{not-the-token}", dir, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL) == NULL,
           "wrong token refused");
    expect(f.instantiate3("x", token, dir, 0, 0, 1, 0, NULL, 0, NULL, logger3, NULL) == NULL,
           "eventModeUsed refused (no event mode)");
    f.c = f.instantiate3("robust3", token, dir, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
    expect(f.c != NULL, "instantiate with the Windows resource path");
    if (!f.c) return;
    fmi2ValueReference vr = 0;
    double x = 0;
    expect(f.set3(f.c, &vr, 1, &x, 2) == 3, "nValues != nValueReferences: fmi3Error");
    robust_states(&f);
    expect(errors3 > 0, "errors were logged through the callback");
    printf("robust3 %s: %d cases, %d failed, %d errors logged\n", name, cases, failures, errors3);
}

int main(int argc, char **argv) {
    if (argc != 2) die("usage: importer PLAN", NULL);
    FILE *plan = fopen(argv[1], "r");
    if (!plan) die("cannot open", argv[1]);
    char line[4096], a[1024], b[1024], c[1024], d[1024];
    while (fgets(line, sizeof line, plan)) {
        char cmd[32];
        if (sscanf(line, "%31s", cmd) != 1) continue;
        if ((strcmp(cmd, "fmu") == 0 || strcmp(cmd, "fmu3") == 0) &&
            sscanf(line, "%*s %1023s %1023s %1023s %1023s", a, b, c, d) == 4) {
            if (nfmus == MAX) die("too many FMUs", NULL);
            Fmu *f = &fmus[nfmus++];
            load(f, a, b, strcmp(cmd, "fmu3") == 0);
            f->c = instantiate_cs(f, a, c, d);
            if (!f->c) die("instantiation failed for", a);
        } else if (strcmp(cmd, "set") == 0 || strcmp(cmd, "seti") == 0 || strcmp(cmd, "setb") == 0) {
            unsigned vr;
            double v;
            if (sscanf(line, "%*s %1023s %u %lf", a, &vr, &v) != 3) die("bad line", line);
            Fmu *f = &fmus[find(a)];
            fmi2ValueReference r = vr;
            if (cmd[3] == 'i')
                check(set_integer(f, &r, (int)v), "setInteger", f);
            else if (cmd[3] == 'b')
                check(set_boolean(f, &r, v != 0), "setBoolean", f);
            else
                check(set_real(f, &r, &v), "set", f);
        } else if (strcmp(cmd, "init") == 0) {
            for (int i = 0; i < nfmus; i++) enter_initialisation(&fmus[i]);
            propagate();
            for (int i = 0; i < nfmus; i++) check(fmus[i].exit_init(fmus[i].c), "exit", &fmus[i]);
        } else if (strcmp(cmd, "link") == 0) {
            unsigned s, t;
            if (sscanf(line, "%*s %1023s %u %1023s %u", a, &s, b, &t) != 4) die("bad line", line);
            links[nlinks].src = find(a);
            links[nlinks].svr = s;
            links[nlinks].dst = find(b);
            links[nlinks].dvr = t;
            nlinks++;
        } else if (strcmp(cmd, "input") == 0) {
            unsigned vr;
            if (sscanf(line, "%*s %1023s %u %lf %lf", a, &vr, &inputs[ninputs].a, &inputs[ninputs].w) != 4) die("bad line", line);
            inputs[ninputs].fmu = find(a);
            inputs[ninputs].vr = vr;
            ninputs++;
        } else if (strcmp(cmd, "record") == 0) {
            unsigned vr;
            if (sscanf(line, "%*s %1023s %u", a, &vr) != 2) die("bad line", line);
            records[nrecords].fmu = find(a);
            records[nrecords].vr = vr;
            nrecords++;
        } else if (strcmp(cmd, "run") == 0) {
            double h;
            long steps, every = 1;
            int n = sscanf(line, "%*s %lf %ld %ld", &h, &steps, &every);
            if (n < 2 || every < 1) die("bad line", line);
            for (long k = 0; k < steps; k++) {
                double t = k * h;
                propagate();
                for (int i = 0; i < ninputs; i++) {
                    double x = inputs[i].w * t;
                    double v = inputs[i].a * x / (1.0 + x * x);
                    Fmu *f = &fmus[inputs[i].fmu];
                    check(set_real(f, &inputs[i].vr, &v), "set", f);
                }
                for (int i = 0; i < nfmus; i++) {
                    int s = do_step(&fmus[i], t, h);
                    if (s != 0) {
                        fprintf(stderr, "importer: doStep of %s at t = %.17g returned %d\n", fmus[i].name, t, s);
                        exit(3);
                    }
                }
                if ((k + 1) % every != 0) continue;
                printf("%.17g", (k + 1) * h);
                for (int i = 0; i < nrecords; i++) {
                    double v;
                    Fmu *f = &fmus[records[i].fmu];
                    check(get_real(f, &records[i].vr, &v), "get", f);
                    printf(",%.17g", v);
                }
                printf("\n");
            }
        } else if (strcmp(cmd, "robust") == 0 && sscanf(line, "%*s %1023s %1023s %1023s %1023s", a, b, c, d) == 4) {
            robust(a, b, c, d);
        } else if (strcmp(cmd, "robust3") == 0 && sscanf(line, "%*s %1023s %1023s %1023s %1023s", a, b, c, d) == 4) {
            robust3(a, b, c, d);
        } else {
            die("bad plan line:", line);
        }
    }
    for (int i = 0; i < nfmus; i++) {
        fmus[i].terminate(fmus[i].c);
        fmus[i].free_instance(fmus[i].c);
    }
    return failures ? 1 : 0;
}
