/* The importer's fmi2CallbackLogger: formats the FMU's printf-style message (the callback
 * is variadic, which stable Rust cannot define) and hands the line to Rust
 * (fmi2_export::importer::log), with the componentEnvironment the instance was given. */
#include <stdarg.h>
#include <stdio.h>

void fmi2_export_importer_log_line(void *env, const char *instance, unsigned int status,
                                   const char *category, const char *message);

void fmi2_export_importer_logger(void *env, const char *instance, unsigned int status,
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
    fmi2_export_importer_log_line(env, instance, status, category, line);
}
