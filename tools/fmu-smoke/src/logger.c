/* The loader's fmi2CallbackFunctions entries that must be C: the FMI logger is variadic
 * (printf-style message + arguments), which stable Rust can call but not define. Built for the
 * loader's own target (gcc on Linux, x86_64-w64-mingw32-gcc for win64), so the variadic ABI is
 * the compiler's, not a guess. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

static const char *status_name(int status) {
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return status >= 0 && status <= 5 ? names[status] : "?";
}

/* Count of Error/Fatal messages, read by the loader after each call, and the last message. */
static volatile long smoke_errors_logged = 0;
static char smoke_last[4096];

long smoke_errors(void) { return smoke_errors_logged; }

void smoke_reset_errors(void) { smoke_errors_logged = 0; }

const char *smoke_last_message(void) { return smoke_last; }

void smoke_logger(void *environment, const char *instance, int status, const char *category, const char *message, ...) {
    char text[4096];
    va_list args;
    (void)environment;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null)", args);
    va_end(args);
    snprintf(smoke_last, sizeof smoke_last, "%s", text);
    if (status >= 3) smoke_errors_logged++;
    fprintf(stderr, "log [%s] %s %s: %s\n", status_name(status), instance ? instance : "(null)", category ? category : "(null)", text);
}

void *smoke_calloc(size_t count, size_t size) { return calloc(count, size); }

void smoke_free(void *pointer) { free(pointer); }
