/* "counter": a small FMI 2.0 Co-Simulation FMU written independently of quadload (no
 * fmi-export, no Rust), compiled by master/tests/common/mod.rs with `cc -shared -fPIC`.
 * Declares the FMI 2.0 types itself so that it needs no header files.
 *
 *   x (Real output, initial exact, start 1):   x += gain * u * h over a step, if enable
 *   u (Real input, continuous), enable (Boolean input, discrete), gain (Integer input, discrete)
 *   n (Integer output): number of steps done
 *   discard_at / error_at (Real parameters): fmi2DoStep returns fmi2Discard / fmi2Error for a
 *     step that would end after them (nothing is computed for that step)
 *   label (String parameter), label_len (Integer output): strlen(label)
 */
#include <stdlib.h>
#include <string.h>
#include <stddef.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
  fmi2CallbackLogger logger;
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define EXPORT __attribute__((visibility("default")))

typedef struct {
  double x, u, t, last_ok, discard_at, error_at;
  int enable, gain, n, log, terminated;
  char label[64];
  char name[64];
  fmi2CallbackFunctions cb;
} M;

#define LOG(m, st, ...) do { if ((m)->log || (st) >= fmi2Discard) (m)->cb.logger((m)->cb.componentEnvironment, (m)->name, st, "logAll", __VA_ARGS__); } while (0)

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)n; (void)cats; ((M *)c)->log = on; return fmi2OK;
}
/* The state after fmi2Instantiate, which fmi2Reset restores. */
static void set_defaults(M *m) {
  m->x = 1.0; m->u = 0.0; m->t = 0.0; m->last_ok = 0.0; m->enable = 1; m->gain = 1; m->n = 0;
  m->terminated = 0; m->discard_at = 1e300; m->error_at = 1e300; strcpy(m->label, "abc");
}
EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type t, fmi2String guid, fmi2String res,
                                     const fmi2CallbackFunctions *f, fmi2Boolean vis, fmi2Boolean log) {
  (void)res; (void)vis;
  if (t != fmi2CoSimulation || strcmp(guid, "{counter-0001}") != 0) return NULL;
  M *m = (M *)f->allocateMemory(1, sizeof(M));
  if (!m) return NULL;
  m->cb = *f; strncpy(m->name, name, sizeof m->name - 1); m->log = log;
  set_defaults(m);
  LOG(m, fmi2OK, "instantiated");
  return m;
}
EXPORT void fmi2FreeInstance(fmi2Component c) { M *m = (M *)c; if (m) m->cb.freeMemory(m); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0, fmi2Boolean stopDef, fmi2Real stop) {
  M *m = (M *)c; (void)tolDef; (void)tol; (void)stopDef; (void)stop; m->t = t0; m->last_ok = t0; return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { LOG((M *)c, fmi2OK, "terminated"); return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { M *m = (M *)c; set_defaults(m); LOG(m, fmi2OK, "reset"); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) switch (vr[i]) {
    case 0: v[i] = m->x; break; case 1: v[i] = m->u; break;
    case 5: v[i] = m->discard_at; break; case 6: v[i] = m->error_at; break;
    default: LOG(m, fmi2Error, "fmi2GetReal: unknown value reference %u", vr[i]); return fmi2Error;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) switch (vr[i]) {
    case 0: m->x = v[i]; break; case 1: m->u = v[i]; break;
    case 5: m->discard_at = v[i]; break; case 6: m->error_at = v[i]; break;
    default: LOG(m, fmi2Error, "fmi2SetReal: cannot set value reference %u", vr[i]); return fmi2Error;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) switch (vr[i]) {
    case 2: v[i] = m->n; break; case 4: v[i] = m->gain; break; case 8: v[i] = (int)strlen(m->label); break;
    default: return fmi2Error;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) { if (vr[i] == 4) m->gain = v[i]; else return fmi2Error; }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) { if (vr[i] == 3) v[i] = m->enable; else return fmi2Error; }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) { if (vr[i] == 3) m->enable = v[i]; else return fmi2Error; }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) { if (vr[i] == 7) v[i] = m->label; else return fmi2Error; }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
  M *m = (M *)c;
  for (size_t i = 0; i < n; i++) {
    if (vr[i] == 7) { strncpy(m->label, v[i], sizeof m->label - 1); m->label[sizeof m->label - 1] = 0; }
    else return fmi2Error;
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
  M *m = (M *)c; (void)noSetPrior;
  if (t + h > m->error_at) { LOG(m, fmi2Error, "step to t = %g goes past error_at", t + h); return fmi2Error; }
  if (t + h > m->discard_at) { m->terminated = 1; LOG(m, fmi2Discard, "step to t = %g goes past discard_at", t + h); return fmi2Discard; }
  if (m->enable) m->x += m->gain * m->u * h;
  m->n += 1; m->t = t + h; m->last_ok = m->t;
  LOG(m, fmi2OK, "doStep t=%g h=%g", t, h);
  return fmi2OK;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, fmi2StatusKind s, fmi2Real *v) {
  if (s != fmi2LastSuccessfulTime) return fmi2Discard; *v = ((M *)c)->last_ok; return fmi2OK;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, fmi2StatusKind s, fmi2Boolean *v) {
  if (s != fmi2Terminated) return fmi2Discard; *v = ((M *)c)->terminated; return fmi2OK;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
