/* The logger the master hands every FMU (fmi2CallbackFunctions.logger). fmi2CallbackLogger is
 * C-variadic, a printf-style message plus its arguments, and stable Rust can call such a function
 * but not define one. So it is defined here: the message is formatted with vsnprintf, the C
 * library's own va_list handling (the variadic ABI is the compiler's, on every platform), and the
 * finished text goes to drillsim_fmi2_log_message in logger.rs.
 *
 * The parameters are fmi2FunctionTypes.h's: fmi2ComponentEnvironment is void *, fmi2String is
 * const char *, fmi2Status an enum passed as an int-sized value (unsigned in fmi2/src/ffi.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

/* logger.rs: prints warnings and errors, keeps the last error per instance; never unwinds. */
extern void drillsim_fmi2_log_message(void *environment, const char *instance, unsigned int status,
                                      const char *category, const char *message);

void drillsim_fmi2_logger(void *environment, const char *instance, unsigned int status,
                          const char *category, const char *message, ...) {
    /* Most messages fit; a longer one gets a buffer of its exact size. */
    char fixed[1024];
    const char *text = fixed;
    char *allocated = NULL;
    va_list args;
    int length;

    if (message == NULL) {
        drillsim_fmi2_log_message(environment, instance, status, category, NULL);
        return;
    }
    va_start(args, message);
    length = vsnprintf(fixed, sizeof fixed, message, args);
    va_end(args);
    if (length < 0) {
        /* The arguments could not be formatted: the unformatted message still says something. */
        text = message;
    } else if ((size_t)length >= sizeof fixed) {
        allocated = malloc((size_t)length + 1);
        if (allocated != NULL) {
            va_start(args, message);
            vsnprintf(allocated, (size_t)length + 1, message, args);
            va_end(args);
            text = allocated;
        } /* out of memory: the truncated text is better than none */
    }
    drillsim_fmi2_log_message(environment, instance, status, category, text);
    free(allocated);
}
