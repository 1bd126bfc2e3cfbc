/* A C host for the FMI 3.0 archives of quadload's FMUs, for valgrind (scripts/valgrind.sh):
 * instantiate (Co-Simulation; Model Exchange too where the description has it), initialize,
 * step, FMU state get / serialize / deserialize / set (the flight after a restored state
 * equals the first bit for bit), every kind of refused call, reset, free, in rounds.
 * Compiled against the standard's headers (fmi3Functions.h as fmi-sys ships them).
 *
 *   fmu3_check [--rounds R] [--steps N] UNPACKED_FMU_DIR
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#define TIME_VR 500000u

static int failures = 0;
static int errors_logged = 0;

#define CHECK(cond, ...)                                                                  \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            fprintf(stderr, "FAILED %s:%d: ", __FILE__, __LINE__);                          \
            fprintf(stderr, __VA_ARGS__);                                                 \
            fprintf(stderr, "\n");                                                        \
            failures++;                                                                   \
        }                                                                                 \
    } while (0)

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                        fmi3String message) {
    (void)env;
    (void)category;
    if (status >= fmi3Error && message && message[0]) errors_logged++;
}

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (fread(s, 1, (size_t)n, f) != (size_t)n) n = 0;
    s[n] = 0;
    fclose(f);
    return s;
}

/* The value of attribute `name` after `from`, copied into `out`. */
static int attribute(const char *from, const char *name, char *out, size_t size) {
    char key[64];
    snprintf(key, sizeof key, "%s=\"", name);
    const char *p = strstr(from, key);
    if (!p) return 0;
    p += strlen(key);
    const char *q = strchr(p, '"');
    if (!q || (size_t)(q - p) >= size) return 0;
    memcpy(out, p, (size_t)(q - p));
    out[q - p] = 0;
    return 1;
}

/* Up to `max` value references of the Float64 variables with causality output, but the
 * MPC's QP solve time: it measures the host's clock, which no restored state repeats. */
static size_t float64_outputs(const char *xml, fmi3ValueReference *vr, size_t max) {
    size_t n = 0;
    for (const char *p = strstr(xml, "<Float64 "); p && n < max; p = strstr(p + 1, "<Float64 ")) {
        const char *end = strchr(p, '>');
        char line[4096], value[32];
        size_t len = (size_t)(end - p) < sizeof line - 1 ? (size_t)(end - p) : sizeof line - 1;
        memcpy(line, p, len);
        line[len] = 0;
        if (strstr(line, "causality=\"output\"") && !strstr(line, "name=\"qp_solve_time\"") &&
            attribute(line, "valueReference", value, sizeof value))
            vr[n++] = (fmi3ValueReference)strtoul(value, NULL, 10);
    }
    return n;
}

#define F(name) name##TYPE *name = (name##TYPE *)dlsym(lib, #name)

int main(int argc, char **argv) {
    int rounds = 2, steps = 100;
    const char *dir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--steps") && i + 1 < argc) steps = atoi(argv[++i]);
        else dir = argv[i];
    }
    if (!dir) {
        fprintf(stderr, "usage: fmu3_check [--rounds R] [--steps N] UNPACKED_FMU_DIR\n");
        return 2;
    }
    char path[4096], token[128], id[128], resources[4096];
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    char *xml = read_file(path);
    CHECK(xml != NULL, "cannot read %s", path);
    if (!xml) return 1;
    const char *interface = strstr(xml, "<CoSimulation");
    CHECK(interface && attribute(xml, "instantiationToken", token, sizeof token) &&
              attribute(interface, "modelIdentifier", id, sizeof id),
          "no token or model identifier");
    int has_me = strstr(xml, "<ModelExchange") != NULL;
    fmi3ValueReference outputs[64];
    size_t n_outputs = float64_outputs(xml, outputs, 64);
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", dir, id);
    snprintf(resources, sizeof resources, "%s/resources/", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    CHECK(lib != NULL, "dlopen %s: %s", path, dlerror());
    if (!lib) return 1;
    F(fmi3InstantiateCoSimulation);
    F(fmi3InstantiateModelExchange);
    F(fmi3FreeInstance);
    F(fmi3EnterInitializationMode);
    F(fmi3ExitInitializationMode);
    F(fmi3DoStep);
    F(fmi3GetFloat64);
    F(fmi3SetFloat64);
    F(fmi3GetFMUState);
    F(fmi3SetFMUState);
    F(fmi3FreeFMUState);
    F(fmi3SerializedFMUStateSize);
    F(fmi3SerializeFMUState);
    F(fmi3DeserializeFMUState);
    F(fmi3Reset);
    F(fmi3Terminate);
    F(fmi3GetString);
    F(fmi3GetContinuousStateDerivatives);
    F(fmi3GetEventIndicators);
    F(fmi3GetNumberOfContinuousStates);
    F(fmi3GetNumberOfEventIndicators);
    F(fmi3GetDirectionalDerivative);
    F(fmi3GetAdjointDerivative);
    F(fmi3UpdateDiscreteStates);
    F(fmi3EnterContinuousTimeMode);
    F(fmi3SetTime);
    F(fmi3GetContinuousStates);
    F(fmi3SetContinuousStates);
    F(fmi3CompletedIntegratorStep);
    const double h = 0.01;
    for (int round = 0; round < rounds; round++) {
        fmi3Instance c = fmi3InstantiateCoSimulation("check", token, resources, fmi3False, fmi3False,
                                                     fmi3False, fmi3False, NULL, 0, NULL,
                                                     log_message, NULL);
        CHECK(c != NULL, "%s: instantiation failed", id);
        if (!c) break;
        /* Refused before initialization. */
        int before = errors_logged;
        fmi3Boolean a, b, e;
        fmi3Float64 last;
        CHECK(fmi3DoStep(c, 0, h, fmi3False, &a, &b, &e, &last) == fmi3Error, "step before init");
        fmi3ValueReference bad = 123456;
        fmi3Float64 v[64];
        CHECK(fmi3GetFloat64(c, &bad, 1, v, 1) == fmi3Error, "unknown reference");
        CHECK(fmi3GetFloat64(c, outputs, n_outputs, v, n_outputs + 1) == fmi3Error, "counts");
        fmi3Float64 nan = NAN;
        CHECK(fmi3SetFloat64(c, &outputs[0], 1, &nan, 1) == fmi3Error, "NaN");
        fmi3String s;
        CHECK(fmi3GetString(c, &bad, 1, &s, 1) == fmi3Error, "string of an unknown reference");
        CHECK(fmi3DeserializeFMUState(c, (const fmi3Byte *)"garbage!", 8, NULL) == fmi3Error,
              "NULL state pointer");
        CHECK(errors_logged >= before + 6, "refusals without a message");
        CHECK(fmi3EnterInitializationMode(c, fmi3False, 0, 0, fmi3False, 0) == fmi3OK, "init");
        CHECK(fmi3ExitInitializationMode(c) == fmi3OK, "exit init");
        double t = 0;
        for (int k = 0; k < steps / 2; k++, t += h)
            CHECK(fmi3DoStep(c, t, h, fmi3False, &a, &b, &e, &last) == fmi3OK, "step %d", k);
        fmi3FMUState state = NULL;
        CHECK(fmi3GetFMUState(c, &state) == fmi3OK, "get state");
        size_t size = 0;
        CHECK(fmi3SerializedFMUStateSize(c, state, &size) == fmi3OK && size > 0, "state size");
        fmi3Byte *bytes = malloc(size);
        CHECK(fmi3SerializeFMUState(c, state, bytes, size) == fmi3OK, "serialize");
        double *first = calloc((size_t)steps * 64, sizeof(double));
        double t0 = t;
        for (int k = 0; k < steps / 2; k++, t += h) {
            fmi3DoStep(c, t, h, fmi3False, &a, &b, &e, &last);
            fmi3GetFloat64(c, outputs, n_outputs, first + (size_t)k * 64, n_outputs);
        }
        fmi3FMUState restored = NULL;
        CHECK(fmi3DeserializeFMUState(c, bytes, size, &restored) == fmi3OK, "deserialize");
        CHECK(fmi3SetFMUState(c, restored) == fmi3OK, "set state");
        t = t0;
        for (int k = 0; k < steps / 2; k++, t += h) {
            fmi3DoStep(c, t, h, fmi3False, &a, &b, &e, &last);
            fmi3GetFloat64(c, outputs, n_outputs, v, n_outputs);
            CHECK(!memcmp(v, first + (size_t)k * 64, n_outputs * sizeof(double)),
                  "%s: the flight after the restored state differs at step %d", id, k);
        }
        bytes[size / 2] ^= 0x20;
        fmi3FMUState corrupt = NULL;
        CHECK(fmi3DeserializeFMUState(c, bytes, size, &corrupt) == fmi3Error, "a changed byte");
        free(bytes);
        free(first);
        CHECK(fmi3FreeFMUState(c, &state) == fmi3OK && state == NULL, "free state");
        CHECK(fmi3FreeFMUState(c, &restored) == fmi3OK, "free restored");
        CHECK(fmi3Terminate(c) == fmi3OK, "terminate");
        CHECK(fmi3Reset(c) == fmi3OK, "reset");
        CHECK(fmi3EnterInitializationMode(c, fmi3False, 0, 0, fmi3False, 0) == fmi3OK, "again");
        CHECK(fmi3ExitInitializationMode(c) == fmi3OK, "exit again");
        fmi3GetFMUState(c, &state); /* freed with the instance */
        fmi3FreeInstance(c);

        if (!has_me) continue;
        fmi3Instance m = fmi3InstantiateModelExchange("check-me", token, resources, fmi3False,
                                                      fmi3False, NULL, log_message);
        CHECK(m != NULL, "%s: Model Exchange instantiation failed", id);
        if (!m) break;
        size_t nx = 0, nz = 0;
        CHECK(fmi3GetNumberOfContinuousStates(m, &nx) == fmi3OK && nx > 0 && nx <= 32, "nx");
        CHECK(fmi3GetNumberOfEventIndicators(m, &nz) == fmi3OK && nz <= 32, "nz");
        CHECK(fmi3EnterInitializationMode(m, fmi3False, 0, 0, fmi3False, 0) == fmi3OK, "me init");
        CHECK(fmi3ExitInitializationMode(m) == fmi3OK, "me exit init");
        fmi3Boolean need, term, nominals, values, defined;
        fmi3Float64 next;
        CHECK(fmi3UpdateDiscreteStates(m, &need, &term, &nominals, &values, &defined, &next) == fmi3OK,
              "update");
        CHECK(fmi3EnterContinuousTimeMode(m) == fmi3OK, "continuous time");
        double x[32], dx[32], z[32];
        t = 0;
        for (int k = 0; k < steps; k++, t += 1e-3) {
            fmi3GetContinuousStates(m, x, nx);
            CHECK(fmi3GetContinuousStateDerivatives(m, dx, nx) == fmi3OK, "derivatives");
            for (size_t i = 0; i < nx; i++) x[i] += 1e-3 * dx[i];
            fmi3SetTime(m, t + 1e-3);
            CHECK(fmi3SetContinuousStates(m, x, nx) == fmi3OK, "set states");
            CHECK(fmi3GetEventIndicators(m, z, nz) == fmi3OK, "indicators");
            fmi3Boolean enter, stop;
            fmi3CompletedIntegratorStep(m, fmi3True, &enter, &stop);
        }
        CHECK(fmi3GetContinuousStateDerivatives(m, dx, nx + 1) == fmi3Error, "wrong nx");
        /* Directional and adjoint derivatives of the first derivative by the first output. */
        fmi3ValueReference unknown[2] = {outputs[0], outputs[1]}, known[1] = {outputs[2]};
        fmi3Float64 seed[2] = {1.0, 0.5}, out[2];
        fmi3GetDirectionalDerivative(m, unknown, 2, known, 1, seed, 1, out, 2);
        fmi3GetAdjointDerivative(m, unknown, 2, known, 1, seed, 2, out, 1);
        CHECK(fmi3GetAdjointDerivative(m, unknown, 2, known, 1, seed, 1, out, 1) == fmi3Error,
              "adjoint lengths");
        fmi3FreeInstance(m);
    }
    dlclose(lib);
    free(xml);
    printf("%s: %d rounds, %d failures\n", id, rounds, failures);
    return failures ? 1 : 0;
}
