/* The FMI 2.0 logger of the fuzz targets: it counts the messages (the driver checks that
 * every error an FMU returns comes with one) and reads every argument it is given. */
#include <stdarg.h>
#include <string.h>

unsigned long fuzz_logged = 0;

void fuzz_fmi2_logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    (void)env; (void)status;
    va_list ap;
    va_start(ap, message);
    /* Every FMU of ours logs with the format "%s": its one argument is a string. */
    const char *text = (message && strcmp(message, "%s") == 0) ? va_arg(ap, const char *) : message;
    va_end(ap);
    if (name) (void)strlen(name);
    if (category) (void)strlen(category);
    if (text) (void)strlen(text);
    fuzz_logged++;
}
