/* The importer's fmi2CallbackLogger: formats the FMU's printf-style message (the callback
 * is variadic, which stable Rust cannot define) and hands the line to Rust
 * (fmi2_export::importer::log), with the componentEnvironment the instance was given.
 * No name here starts with fmi2: an FMU built beside the importer must not export them
 * (fmi2-exports.map keeps fmi2*). */
#include <stdarg.h>
#include <stdio.h>

void importer_log_line_of_fmi2_export(void *env, const char *instance, unsigned int status,
                                   const char *category, const char *message);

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
    importer_log_line_of_fmi2_export(env, instance, status, category, line);
}
