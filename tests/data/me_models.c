/* Three small FMI 2.0 Model Exchange FMUs written independently of quadload (no fmi-export,
 * no Rust), for the master's Model Exchange runner; compiled by tests/src/exchange.rs with
 * `cc -shared -fPIC -DMODEL=n`. Each has a known solution:
 *
 *   MODEL 1, "ball" (state events): h' = v, v' = -g; the indicator h; at h = 0 falling,
 *     v := -e v (valuesOfContinuousStatesChanged). Bounce k (1-based) at
 *     t_1 = sqrt(2 h0 / g), t_(k+1) = t_k + 2 e^k sqrt(2 g h0) / g. Integer output: bounces.
 *   MODEL 2, "oscillator" (no events, an input): x' = v, v' = -w^2 x + u.
 *   MODEL 3, "ticker" (time events): s' = n, n := n + 1 at t = period, 2 period, ... (an
 *     Integer output, announced through nextEventTime), so s(t) = sum_k max(t - k period, 0).
 *
 * Declares the FMI 2.0 types itself so that it needs no header files. Calls in a wrong
 * order are not policed here (the project's own FMUs are; this is a test partner).
 */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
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
  fmi2Boolean newDiscreteStatesNeeded;
  fmi2Boolean terminateSimulation;
  fmi2Boolean nominalsOfContinuousStatesChanged;
  fmi2Boolean valuesOfContinuousStatesChanged;
  fmi2Boolean nextEventTimeDefined;
  fmi2Real nextEventTime;
} fmi2EventInfo;

#define EXPORT __attribute__((visibility("default")))

#if MODEL == 1
#define GUID "{me-ball-0001}"
#define NX 2
#define NZ 1
#elif MODEL == 2
#define GUID "{me-oscillator-0001}"
#define NX 2
#define NZ 0
#elif MODEL == 3
#define GUID "{me-ticker-0001}"
#define NX 1
#define NZ 0
#else
#error "MODEL must be 1, 2 or 3"
#endif

typedef struct {
  double t;
  double x[2];
  double p[2];  /* ball: g, e; oscillator: w, u; ticker: period */
  int n;        /* ball: bounces; ticker: ticks */
  double next_tick, t0;
  int log;
  char name[64];
  fmi2CallbackFunctions cb;
} M;

#define LOG(m, st, ...) do { if ((m)->log || (st) >= fmi2Discard) (m)->cb.logger((m)->cb.componentEnvironment, (m)->name, st, "logAll", __VA_ARGS__); } while (0)

static void defaults(M *m) {
  m->t = 0.0;
  m->t0 = 0.0;
  m->n = 0;
#if MODEL == 1
  m->x[0] = 1.0; m->x[1] = 0.0; m->p[0] = 9.81; m->p[1] = 0.7;
#elif MODEL == 2
  m->x[0] = 1.0; m->x[1] = 0.0; m->p[0] = 2.0; m->p[1] = 0.0;
#else
  m->x[0] = 0.0; m->x[1] = 0.0; m->p[0] = 0.25;
#endif
  m->next_tick = m->p[0];
}

static void derivatives(const M *m, double *dx) {
#if MODEL == 1
  dx[0] = m->x[1]; dx[1] = -m->p[0];
#elif MODEL == 2
  dx[0] = m->x[1]; dx[1] = -m->p[0] * m->p[0] * m->x[0] + m->p[1];
#else
  dx[0] = (double)m->n;
#endif
}

/* Value references: ball 0 h, 1 der(h), 2 v, 3 der(v), 4 g, 5 e; oscillator 0 x, 1 der(x),
 * 2 v, 3 der(v), 4 w, 5 u; ticker 0 s, 1 der(s), 2 period. Integer 0: bounces or ticks. */
static double *real_ref(M *m, fmi2ValueReference vr) {
  switch (vr) {
  case 0: return &m->x[0];
#if NX == 2
  case 2: return &m->x[1];
  case 4: return &m->p[0];
  case 5: return &m->p[1];
#else
  case 2: return &m->p[0];
#endif
  default: return NULL;
  }
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)n; (void)cats; ((M *)c)->log = on; return fmi2OK;
}
EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type t, fmi2String guid, fmi2String res,
                                     const fmi2CallbackFunctions *f, fmi2Boolean vis, fmi2Boolean log) {
  (void)res; (void)vis;
  if (t != fmi2ModelExchange || !guid || strcmp(guid, GUID) != 0 || !f || !f->allocateMemory) return NULL;
  M *m = (M *)f->allocateMemory(1, sizeof(M));
  if (!m) return NULL;
  m->cb = *f; strncpy(m->name, name ? name : "", sizeof m->name - 1); m->log = log;
  defaults(m);
  return m;
}
EXPORT void fmi2FreeInstance(fmi2Component c) { if (c) ((M *)c)->cb.freeMemory(c); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
  (void)tol_defined; (void)tol; (void)stop_defined; (void)stop; ((M *)c)->t = start; return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  M *m = (M *)c;
#if MODEL == 3
  if (!(m->p[0] > 0.0)) { LOG(m, fmi2Error, "period = %g: expected > 0", m->p[0]); return fmi2Error; }
  m->t0 = m->t;
  m->next_tick = m->t0 + m->p[0];
#endif
  (void)m;
  return fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { defaults((M *)c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  M *m = (M *)c;
  double dx[2] = {0.0, 0.0};
  derivatives(m, dx);
  for (size_t i = 0; i < n; i++) {
    if (vr[i] == 1) { v[i] = dx[0]; continue; }
    if (NX == 2 && vr[i] == 3) { v[i] = dx[1]; continue; }
    double *p = real_ref(m, vr[i]);
    if (!p) { LOG(m, fmi2Error, "fmi2GetReal: unknown value reference %u", vr[i]); return fmi2Error; }
    v[i] = *p;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) {
    double *p = real_ref(m, vr[i]);
    if (!p) { LOG(m, fmi2Error, "fmi2SetReal: value reference %u cannot be set", vr[i]); return fmi2Error; }
    *p = v[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) {
    if (vr[i] != 0) { LOG(m, fmi2Error, "fmi2GetInteger: unknown value reference %u", vr[i]); return fmi2Error; }
    v[i] = m->n;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  (void)vr; (void)v; if (n) { LOG((M *)c, fmi2Error, "fmi2SetInteger: nothing to set"); return fmi2Error; } return fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  (void)vr; (void)v; if (n) { LOG((M *)c, fmi2Error, "fmi2GetBoolean: no Booleans"); return fmi2Error; } return fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  (void)vr; (void)v; if (n) { LOG((M *)c, fmi2Error, "fmi2SetBoolean: no Booleans"); return fmi2Error; } return fmi2OK;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  (void)vr; (void)v; if (n) { LOG((M *)c, fmi2Error, "fmi2GetString: no Strings"); return fmi2Error; } return fmi2OK;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  (void)vr; (void)v; if (n) { LOG((M *)c, fmi2Error, "fmi2SetString: no Strings"); return fmi2Error; } return fmi2OK;
}

#define UNSUPPORTED(call) do { LOG((M *)c, fmi2Error, call ": not supported by this test FMU"); return fmi2Error; } while (0)
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2GetFMUstate"); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; UNSUPPORTED("fmi2SetFMUstate"); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED("fmi2FreeFMUstate"); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; UNSUPPORTED("fmi2SerializedFMUstateSize"); }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; UNSUPPORTED("fmi2SerializeFMUstate"); }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; UNSUPPORTED("fmi2DeSerializeFMUstate"); }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
  (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz; UNSUPPORTED("fmi2GetDirectionalDerivative");
}

EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
  M *m = (M *)c;
  info->newDiscreteStatesNeeded = 0;
  info->terminateSimulation = 0;
  info->nominalsOfContinuousStatesChanged = 0;
  info->valuesOfContinuousStatesChanged = 0;
  info->nextEventTimeDefined = 0;
  info->nextEventTime = 0.0;
#if MODEL == 1
  if (m->x[0] <= 0.0 && m->x[1] < 0.0) {
    m->x[0] = DBL_MIN;
    m->x[1] = -m->p[1] * m->x[1];
    m->n += 1;
    info->valuesOfContinuousStatesChanged = 1;
    LOG(m, fmi2OK, "bounce %d at t = %.17g", m->n, m->t);
  }
#elif MODEL == 3
  /* A tick is due once the host's time has reached it (to round-off). */
  while (m->t >= m->next_tick - 1e-12 * fmax(1.0, fabs(m->next_tick))) {
    m->n += 1;
    m->next_tick = m->t0 + m->p[0] * (m->n + 1);
    LOG(m, fmi2OK, "tick %d at t = %.17g", m->n, m->t);
  }
  info->nextEventTimeDefined = 1;
  info->nextEventTime = m->next_tick;
#endif
  (void)m;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_prior, fmi2Boolean *enter, fmi2Boolean *term) {
  (void)c; (void)no_prior; *enter = 0; *term = 0; return fmi2OK;
}
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((M *)c)->t = t; return fmi2OK; }
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  M *m = (M *)c;
  if (nx != NX) { LOG(m, fmi2Error, "fmi2SetContinuousStates: nx = %zu, expected %d", nx, NX); return fmi2Error; }
  for (size_t i = 0; i < nx; i++) m->x[i] = x[i];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
  M *m = (M *)c;
  if (nx != NX) { LOG(m, fmi2Error, "fmi2GetDerivatives: nx = %zu, expected %d", nx, NX); return fmi2Error; }
  derivatives(m, dx);
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
  M *m = (M *)c;
  if (nz != NZ) { LOG(m, fmi2Error, "fmi2GetEventIndicators: nz = %zu, expected %d", nz, NZ); return fmi2Error; }
#if MODEL == 1
  z[0] = m->x[0];
#endif
  (void)z;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  M *m = (M *)c;
  if (nx != NX) { LOG(m, fmi2Error, "fmi2GetContinuousStates: nx = %zu, expected %d", nx, NX); return fmi2Error; }
  for (size_t i = 0; i < nx; i++) x[i] = m->x[i];
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  (void)c; for (size_t i = 0; i < nx; i++) x[i] = 1.0; return fmi2OK;
}
