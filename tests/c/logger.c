/* The fmi2CallbackLogger for tests: formats the message and hands it to Rust. */
#include <stdarg.h>
#include <stdio.h>

typedef void *fmi2ComponentEnvironment;
typedef int fmi2Status;

extern void quadload_test_record_log(const char *instance, int status, const char *category, const char *message);

void quadload_test_logger(fmi2ComponentEnvironment env, const char *instance, fmi2Status status,
                          const char *category, const char *message, ...) {
    char buffer[4096];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(buffer, sizeof buffer, message ? message : "", args);
    va_end(args);
    quadload_test_record_log(instance ? instance : "", status, category ? category : "", buffer);
}
