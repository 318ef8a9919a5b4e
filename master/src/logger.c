/* FMI 2.0's logger callback for the master. The callback is variadic (its message is a printf
 * format), which stable Rust cannot define, so this formats the message and hands it to
 * flexarm_fmi2_log (master/src/logger.rs), which checks every argument: a NULL string, an
 * invalid status or a huge message from a third-party FMU must not take the master down. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

void flexarm_fmi2_log(void *environment, const char *instance, int status, const char *category,
                      const char *message);

void flexarm_fmi2_logger(void *environment, const char *instance, int status,
                         const char *category, const char *format, ...) {
    char small[2048];
    va_list args;
    if (format == NULL) {
        flexarm_fmi2_log(environment, instance, status, category, NULL);
        return;
    }
    va_start(args, format);
    int n = vsnprintf(small, sizeof small, format, args);
    va_end(args);
    if (n < 0) {
        /* Not a format vsnprintf understands: the text as it came. */
        flexarm_fmi2_log(environment, instance, status, category, format);
    } else if ((size_t)n < sizeof small) {
        flexarm_fmi2_log(environment, instance, status, category, small);
    } else {
        /* Longer: up to 1 MiB, the rest cut. */
        size_t size = (size_t)n + 1 < (1u << 20) ? (size_t)n + 1 : (1u << 20);
        char *big = malloc(size);
        if (big == NULL) {
            flexarm_fmi2_log(environment, instance, status, category, small);
            return;
        }
        va_start(args, format);
        vsnprintf(big, size, format, args);
        va_end(args);
        flexarm_fmi2_log(environment, instance, status, category, big);
        free(big);
    }
}
