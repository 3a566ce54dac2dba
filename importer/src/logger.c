/* The importer's fmi2CallbackLogger: formats the FMU's printf-style message (the callback
 * is variadic, which stable Rust cannot define) and hands the line to Rust
 * (fmi_import::log), with the componentEnvironment the instance was given.
 * It finds Rust through the environment (a LogSink starts with the function to call), not
 * through a symbol: an FMU built beside the importer then exports nothing of it. */
#include <stdarg.h>
#include <stdio.h>

/* The start of fmi_import::LogSink (repr(C)): the function to hand a line to. */
typedef struct {
    void (*log)(void *env, const char *instance, unsigned int status, const char *category,
                const char *message);
} Sink;

void importer_logger_of_fmi2_export(void *env, const char *instance, unsigned int status,
                                 const char *category, const char *message, ...) {
    char line[16384];
    va_list args;
    va_start(args, message);
    if (message == NULL) {
        line[0] = '\0';
    } else {
        vsnprintf(line, sizeof line, message, args);
    }
    va_end(args);
    if (env == NULL) {
        fprintf(stderr, "[%s] %s\n", instance ? instance : "", line);
    } else {
        ((Sink *)env)->log(env, instance, status, category, line);
    }
}
