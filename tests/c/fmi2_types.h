/* The FMI 2.0 types the hand-written Co-Simulation FMUs of tests/c (DcMotor, Integrator) use,
 * declared here rather than taken from the FMI headers: the FMUs stay independent of any FMI
 * library, and of flexarm's. */
#ifndef FMI2_TYPES_H
#define FMI2_TYPES_H
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef void (*Logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct { Logger logger; void *alloc; void *free; void *step; fmi2ComponentEnvironment env; } Callbacks;
#endif
