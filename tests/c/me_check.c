/* me_check: a host in plain C that flies one unpacked QuadLoadPlant FMU through its FMI 2.0
 * Model Exchange interface, meant to run under valgrind (scripts/valgrind.sh) beside
 * fmu_check (which drives the Co-Simulation interface):
 *
 *   - rounds of instantiate / setup / initialize / the event iteration / a flip flown with
 *     explicit Euler steps (the cable goes slack and taut again: each sign change of an
 *     event indicator handled in event mode) / terminate / free;
 *   - fmi2Get/Set/FreeFMUstate and fmi2(De)SerializeFMUstate in continuous-time mode, the
 *     flight flown on from the restored state (it must repeat bit for bit);
 *   - a full directional-derivative Jacobian at every 100th step;
 *   - fmi2Reset and the flight again (bit for bit);
 *   - calls a conforming host never makes, each of which must return fmi2Error (a wrong number
 *     of states or indicators, NaN states, NULL buffers).
 *
 *   me_check [--rounds R] [--steps S] UNPACKED_FMU_DIR
 *
 * Declares the FMI 2.0 types itself, as tests/data/counter.c does. Any check that fails prints
 * one line naming the call and exits with status 1. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
  fmi2CallbackLogger logger;
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
  fmi2Boolean newDiscreteStatesNeeded, terminateSimulation, nominalsOfContinuousStatesChanged,
      valuesOfContinuousStatesChanged, nextEventTimeDefined;
  fmi2Real nextEventTime;
} fmi2EventInfo;

#define NX 10
#define NZ 2
#define H 1e-4

static void die(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "me_check: ");
  vfprintf(stderr, fmt, ap);
  fprintf(stderr, "\n");
  va_end(ap);
  exit(1);
}

static int errors_logged;
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
  (void)env; (void)category;
  if (status >= fmi2Error) errors_logged++;
  if (getenv("ME_CHECK_VERBOSE")) {
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s] ", instance ? instance : "?");
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
  }
}

/* The functions used, looked up once. */
static struct {
  fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
  void (*free_instance)(fmi2Component);
  fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
  fmi2Status (*enter_init)(fmi2Component), (*exit_init)(fmi2Component), (*terminate)(fmi2Component), (*reset)(fmi2Component);
  fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
  fmi2Status (*enter_event)(fmi2Component), (*enter_ct)(fmi2Component);
  fmi2Status (*new_discrete)(fmi2Component, fmi2EventInfo *);
  fmi2Status (*completed)(fmi2Component, fmi2Boolean, fmi2Boolean *, fmi2Boolean *);
  fmi2Status (*set_time)(fmi2Component, fmi2Real);
  fmi2Status (*set_states)(fmi2Component, const fmi2Real *, size_t);
  fmi2Status (*get_derivatives)(fmi2Component, fmi2Real *, size_t), (*get_indicators)(fmi2Component, fmi2Real *, size_t),
      (*get_states)(fmi2Component, fmi2Real *, size_t);
  fmi2Status (*get_state)(fmi2Component, fmi2FMUstate *), (*set_state)(fmi2Component, fmi2FMUstate),
      (*free_state)(fmi2Component, fmi2FMUstate *);
  fmi2Status (*state_size)(fmi2Component, fmi2FMUstate, size_t *);
  fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
  fmi2Status (*deserialize)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
  fmi2Status (*directional)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2ValueReference *, size_t,
                            const fmi2Real *, fmi2Real *);
} F;

static void *sym(void *lib, const char *name) {
  void *p = dlsym(lib, name);
  if (!p) die("the library exports no %s", name);
  return p;
}

static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) die("cannot open %s", path);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *text = malloc((size_t)n + 1);
  if (!text || fread(text, 1, (size_t)n, f) != (size_t)n) die("cannot read %s", path);
  text[n] = 0;
  fclose(f);
  return text;
}

/* The value reference of the variable named `name` in the description. */
static fmi2ValueReference vr_of(const char *xml, const char *name) {
  char pattern[96];
  snprintf(pattern, sizeof pattern, "name=\"%s\" valueReference=\"", name);
  const char *at = strstr(xml, pattern);
  if (!at) die("modelDescription.xml has no variable %s", name);
  return (fmi2ValueReference)strtoul(at + strlen(pattern), NULL, 10);
}

static void ok(fmi2Status s, const char *call) {
  if (s != fmi2OK) die("%s returned %d", call, (int)s);
}

/* A call that must be refused with fmi2Error and a message through the logger. */
static void refused(fmi2Status s, const char *call) {
  static int seen;
  if (s != fmi2Error) die("%s was not refused (status %d)", call, (int)s);
  if (errors_logged == seen) die("%s was refused without a message", call);
  seen = errors_logged;
}

static fmi2ValueReference F1, F2, STATE_VR[NX], DER_VR[NX];

static void thrusts(double t, double *u) {
  if (t < 0.12) { u[0] = 0.0; u[1] = 4.0; }
  else if (t < 0.24) { u[0] = 4.0; u[1] = 0.0; }
  else { u[0] = 2.0; u[1] = 2.0; }
}

static void iterate_events(fmi2Component c, double *x) {
  fmi2EventInfo info;
  do {
    ok(F.new_discrete(c, &info), "fmi2NewDiscreteStates");
    if (info.terminateSimulation) die("the plant asked to terminate");
  } while (info.newDiscreteStatesNeeded);
  ok(F.enter_ct(c), "fmi2EnterContinuousTimeMode");
  ok(F.get_states(c, x, NX), "fmi2GetContinuousStates");
}

/* From (t, x) in continuous-time mode, `steps` Euler steps; returns the events handled. */
static int fly(fmi2Component c, double *t, double *x, int steps, int jacobians) {
  double dx[NX], z[NZ], z_new[NZ], u[2], column[NX], one = 1.0;
  int events = 0;
  ok(F.get_indicators(c, z, NZ), "fmi2GetEventIndicators");
  for (int k = 0; k < steps; k++) {
    thrusts(*t, u);
    fmi2ValueReference in[2] = {F1, F2};
    ok(F.set_real(c, in, 2, u), "fmi2SetReal (inputs)");
    ok(F.get_derivatives(c, dx, NX), "fmi2GetDerivatives");
    if (jacobians && k % 100 == 0) {
      for (int j = 0; j < NX; j++)
        ok(F.directional(c, DER_VR, NX, &STATE_VR[j], 1, &one, column), "fmi2GetDirectionalDerivative");
      ok(F.directional(c, DER_VR, NX, &F1, 1, &one, column), "fmi2GetDirectionalDerivative (F1)");
    }
    for (int i = 0; i < NX; i++) x[i] += H * dx[i];
    *t += H;
    ok(F.set_time(c, *t), "fmi2SetTime");
    ok(F.set_states(c, x, NX), "fmi2SetContinuousStates");
    ok(F.get_indicators(c, z_new, NZ), "fmi2GetEventIndicators");
    fmi2Boolean enter = 0, terminate = 0;
    ok(F.completed(c, 1, &enter, &terminate), "fmi2CompletedIntegratorStep");
    int crossed = 0;
    for (int i = 0; i < NZ; i++) crossed |= (z[i] > 0) != (z_new[i] > 0);
    if (crossed || enter) {
      ok(F.enter_event(c), "fmi2EnterEventMode");
      iterate_events(c, x);
      ok(F.get_indicators(c, z_new, NZ), "fmi2GetEventIndicators");
      events++;
    }
    memcpy(z, z_new, sizeof z);
  }
  return events;
}

static fmi2Component start(const char *name, const char *guid, const char *uri, fmi2CallbackFunctions *cb,
                           double *x) {
  fmi2Component c = F.instantiate(name, fmi2ModelExchange, guid, uri, cb, 0, 0);
  if (!c) die("fmi2Instantiate (Model Exchange) returned NULL");
  double u[2];
  thrusts(0.0, u);
  fmi2ValueReference in[2] = {F1, F2};
  ok(F.set_real(c, in, 2, u), "fmi2SetReal (initial inputs)");
  ok(F.setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
  ok(F.enter_init(c), "fmi2EnterInitializationMode");
  ok(F.exit_init(c), "fmi2ExitInitializationMode");
  iterate_events(c, x);
  return c;
}

int main(int argc, char **argv) {
  int rounds = 2, steps = 10000;
  const char *dir = NULL;
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = atoi(argv[++i]);
    else if (!strcmp(argv[i], "--steps") && i + 1 < argc) steps = atoi(argv[++i]);
    else dir = argv[i];
  }
  if (!dir || rounds < 1 || steps < 100) die("usage: me_check [--rounds R] [--steps S>=100] UNPACKED_FMU_DIR");
  char path[4096];
  snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
  char *xml = read_file(path);
  const char *g = strstr(xml, "guid=\"");
  if (!g) die("modelDescription.xml has no guid");
  char guid[128];
  g += 6;
  size_t n = strcspn(g, "\"");
  if (n >= sizeof guid) die("guid too long");
  memcpy(guid, g, n);
  guid[n] = 0;
  F1 = vr_of(xml, "F1");
  F2 = vr_of(xml, "F2");
  const char *names[NX] = {"y_L", "z_L", "phi_L", "phi_Q", "dy_L", "dz_L", "dphi_L", "dphi_Q", "r", "dr"};
  for (int i = 0; i < NX; i++) {
    char der[32];
    snprintf(der, sizeof der, "der(%s)", names[i]);
    STATE_VR[i] = vr_of(xml, names[i]);
    DER_VR[i] = vr_of(xml, der);
  }
  snprintf(path, sizeof path, "%s/binaries/linux64/QuadLoadPlant.so", dir);
  void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!lib) die("dlopen %s: %s", path, dlerror());
  F.instantiate = sym(lib, "fmi2Instantiate");
  F.free_instance = sym(lib, "fmi2FreeInstance");
  F.setup = sym(lib, "fmi2SetupExperiment");
  F.enter_init = sym(lib, "fmi2EnterInitializationMode");
  F.exit_init = sym(lib, "fmi2ExitInitializationMode");
  F.terminate = sym(lib, "fmi2Terminate");
  F.reset = sym(lib, "fmi2Reset");
  F.set_real = sym(lib, "fmi2SetReal");
  F.enter_event = sym(lib, "fmi2EnterEventMode");
  F.enter_ct = sym(lib, "fmi2EnterContinuousTimeMode");
  F.new_discrete = sym(lib, "fmi2NewDiscreteStates");
  F.completed = sym(lib, "fmi2CompletedIntegratorStep");
  F.set_time = sym(lib, "fmi2SetTime");
  F.set_states = sym(lib, "fmi2SetContinuousStates");
  F.get_derivatives = sym(lib, "fmi2GetDerivatives");
  F.get_indicators = sym(lib, "fmi2GetEventIndicators");
  F.get_states = sym(lib, "fmi2GetContinuousStates");
  F.get_state = sym(lib, "fmi2GetFMUstate");
  F.set_state = sym(lib, "fmi2SetFMUstate");
  F.free_state = sym(lib, "fmi2FreeFMUstate");
  F.state_size = sym(lib, "fmi2SerializedFMUstateSize");
  F.serialize = sym(lib, "fmi2SerializeFMUstate");
  F.deserialize = sym(lib, "fmi2DeSerializeFMUstate");
  F.directional = sym(lib, "fmi2GetDirectionalDerivative");

  char uri[4200];
  snprintf(uri, sizeof uri, "file://%s/resources", dir);
  fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
  int half = steps / 2;
  for (int round = 0; round < rounds; round++) {
    double x[NX], t = 0.0, first[NX], again[NX], t_again;
    fmi2Component c = start("me-check", guid, uri, &cb, x);
    int events = fly(c, &t, x, half, 1);
    /* Save, serialize and restore the state in continuous-time mode. */
    fmi2FMUstate saved = NULL, restored = NULL;
    ok(F.get_state(c, &saved), "fmi2GetFMUstate");
    size_t size = 0;
    ok(F.state_size(c, saved, &size), "fmi2SerializedFMUstateSize");
    fmi2Byte *bytes = malloc(size);
    if (!bytes) die("out of memory");
    ok(F.serialize(c, saved, bytes, size), "fmi2SerializeFMUstate");
    ok(F.deserialize(c, bytes, size, &restored), "fmi2DeSerializeFMUstate");
    free(bytes);
    double t_half = t, x_half[NX];
    memcpy(x_half, x, sizeof x);
    events += fly(c, &t, x, steps - half, 0);
    memcpy(first, x, sizeof x);
    ok(F.set_state(c, restored), "fmi2SetFMUstate");
    memcpy(again, x_half, sizeof x_half);
    t_again = t_half;
    fly(c, &t_again, again, steps - half, 0);
    if (memcmp(first, again, sizeof first) != 0) die("the flight from a restored state differs");
    ok(F.free_state(c, &saved), "fmi2FreeFMUstate");
    ok(F.free_state(c, &restored), "fmi2FreeFMUstate");
    if (steps >= 2400 && events < 2) die("the flip gave %d events, expected slack and taut again", events);
    /* Calls a conforming host never makes. */
    double nan_x[NX];
    memcpy(nan_x, x, sizeof x);
    nan_x[2] = NAN;
    refused(F.set_states(c, x, NX - 1), "fmi2SetContinuousStates with nx - 1");
    refused(F.set_states(c, nan_x, NX), "fmi2SetContinuousStates with a NaN");
    refused(F.get_indicators(c, NULL, NZ), "fmi2GetEventIndicators into NULL");
    refused(F.get_derivatives(c, x, NX + 1), "fmi2GetDerivatives with nx + 1");
    /* Reset and the first half again, bit for bit. */
    ok(F.reset(c), "fmi2Reset");
    double y[NX], s = 0.0;
    double u[2];
    thrusts(0.0, u);
    fmi2ValueReference in[2] = {F1, F2};
    ok(F.set_real(c, in, 2, u), "fmi2SetReal (after reset)");
    ok(F.setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    ok(F.enter_init(c), "fmi2EnterInitializationMode");
    ok(F.exit_init(c), "fmi2ExitInitializationMode");
    iterate_events(c, y);
    fly(c, &s, y, half, 0);
    if (memcmp(y, x_half, sizeof y) != 0) die("the flight after fmi2Reset differs");
    ok(F.terminate(c), "fmi2Terminate");
    F.free_instance(c);
    printf("me_check: round %d: %d events, t = %.4f, y_L = %.6f, z_L = %.6f\n", round + 1, events, t, first[0], first[1]);
  }
  free(xml);
  dlclose(lib);
  return 0;
}
