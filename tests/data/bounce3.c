/* "bounce3": a small FMI 3.0 FMU (Co-Simulation and Model Exchange in one binary) written
 * independently of quadload (no fmi-export, no Rust), compiled by quadload_tests::fmi3 against
 * the standard's fmi3Functions.h (as fmi-sys ships it), so every definition is checked
 * against the standard's declaration.
 *
 *   x[2] = (h, v) (Float64 array output, the continuous states, start 1 0): a ball,
 *     h' = v, v' = a with a = -g + (enable ? gain * u : 0); at h = 0 moving down it bounces,
 *     v := -e v, and rests (h = v = 0) once |v| < v_min after a bounce (while a <= 0).
 *   Co-Simulation steps with the exact piecewise solution (bounce times in closed form);
 *   Model Exchange gives the derivatives, the event indicator z = h (1 while resting), the
 *   bounce in event mode and time events every 0.25 s (ticks). Both interfaces count
 *   bounces (Int32) and ticks (UInt16).
 *   Types: u Float64 input, gain Int8 input, enable Boolean input, h32 Float32 output,
 *   resting Boolean output, label String parameter -> label_len UInt64 output, blob Binary
 *   parameter -> blob_sum UInt8 output.
 *   Faults on demand (parameters): a step ending after error_at returns fmi3Error, after
 *   discard_at fmi3Discard (lastSuccessfulTime = its start), after fatal_at fmi3Fatal;
 *   misbehave = 1 makes fmi3DoStep return the status code 7, 2 writes the byte 2 into
 *   terminateSimulation.
 *   FMU states (get, set, free, serialize with a tag, deserialize), directional derivatives
 *   of der(x) by x and u; every call in a wrong state, an unknown value reference, a
 *   non-finite value or a bad array size is refused with fmi3Error and a message.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "fmi3Functions.h"

#define TOKEN "{bounce3-0001}"

enum Mode { INSTANTIATED, INIT, STEP, EVENT, CONTINUOUS, TERMINATED };

typedef struct {
  double h, v, t, g, e, u, v_min, error_at, discard_at, fatal_at;
  int gain, enable, bounces, ticks, resting, misbehave, pending_bounce;
  char label[64];
  unsigned char blob[16];
  size_t blob_len;
} State;

typedef struct {
  State s;
  int mode, me, event_mode_used, early_return_allowed, log, fatal;
  char name[64];
  fmi3InstanceEnvironment env;
  fmi3LogMessageCallback logger;
} M;

#define LOG(m, st, ...) do { if ((m)->logger && ((m)->log || (st) >= fmi3Discard)) { \
  char msg_[256]; snprintf(msg_, sizeof msg_, __VA_ARGS__); \
  (m)->logger((m)->env, st, "logAll", msg_); } } while (0)
#define FAIL(m, ...) do { LOG(m, fmi3Error, __VA_ARGS__); return fmi3Error; } while (0)
#define NEED(m, cond, call) do { if (!(m)) return fmi3Error; \
  if ((m)->fatal) return fmi3Error; \
  if (!(cond)) FAIL(m, "%s is not allowed in the current state", call); } while (0)

static void defaults(State *s) {
  memset(s, 0, sizeof *s);
  s->h = 1.0; s->v = 0.0; s->g = 9.81; s->e = 0.7; s->v_min = 0.1; s->gain = 1; s->enable = 1;
  s->error_at = 1e300; s->discard_at = 1e300; s->fatal_at = 1e300;
  strcpy(s->label, "abc");
  s->blob[0] = 1; s->blob[1] = 2; s->blob[2] = 0xff; s->blob_len = 3;
}

static double accel(const State *s) { return -s->g + (s->enable ? s->gain * s->u : 0.0); }

/* The first time tau in (0, limit] at which h + v tau + a tau^2 / 2 = 0 while moving down,
 * or a negative number. */
static double time_to_ground(double h, double v, double a, double limit) {
  double best = -1.0;
  if (a == 0.0) {
    if (v < 0.0) best = -h / v;
  } else {
    double d = v * v - 2.0 * a * h;
    if (d >= 0.0) {
      double r = sqrt(d), q = -0.5 * (v + (v >= 0 ? r : -r));
      double roots[2] = { q / (0.5 * a), q != 0.0 ? h / q : -1.0 };
      for (int i = 0; i < 2; i++) {
        double tau = roots[i];
        /* a root where the ball arrives moving down (v + a tau < 0) */
        if (tau > 1e-12 && v + a * tau < 0.0 && (best < 0.0 || tau < best)) best = tau;
      }
    }
  }
  return best <= limit ? best : -1.0;
}

static void count_ticks(State *s) {
  while ((s->ticks + 1) * 0.25 <= s->t + 1e-12) s->ticks++;
}

static void bounce(State *s) {
  s->v = -s->e * s->v; s->h = 0.0; s->bounces++;
  if (fabs(s->v) < s->v_min && accel(s) <= 0.0) { s->resting = 1; s->v = 0.0; }
}

static int vr_count(fmi3ValueReference vr) { return vr == 1 || vr == 2 ? 2 : 1; }

/* ---------------------------------------------------------------- common functions */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
  (void)n; (void)cats; M *m = c; if (!m) return fmi3Error; m->log = on; return fmi3OK;
}

static M *instantiate(fmi3String name, fmi3String token, fmi3Boolean log,
                      fmi3InstanceEnvironment env, fmi3LogMessageCallback logger, int me) {
  if (!name || !token || strcmp(token, TOKEN) != 0) {
    if (logger) logger(env, fmi3Error, "logAll", "wrong instantiation token");
    return NULL;
  }
  M *m = calloc(1, sizeof(M));
  if (!m) return NULL;
  defaults(&m->s);
  strncpy(m->name, name, sizeof m->name - 1);
  m->env = env; m->logger = logger; m->log = log; m->me = me; m->mode = INSTANTIATED;
  return m;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean visible, fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger) {
  (void)res; (void)visible;
  return instantiate(name, token, log, env, logger, 1);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean visible, fmi3Boolean log, fmi3Boolean event_mode, fmi3Boolean early,
    const fmi3ValueReference req[], size_t n_req, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback logger, fmi3IntermediateUpdateCallback update) {
  (void)res; (void)visible; (void)req; (void)n_req; (void)update;
  M *m = instantiate(name, token, log, env, logger, 0);
  if (m) { m->event_mode_used = event_mode; m->early_return_allowed = early; }
  return m;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String res,
    fmi3Boolean visible, fmi3Boolean log, fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
    fmi3ClockUpdateCallback cu, fmi3LockPreemptionCallback lp, fmi3UnlockPreemptionCallback up) {
  (void)name; (void)token; (void)res; (void)visible; (void)log; (void)cu; (void)lp; (void)up;
  if (logger) logger(env, fmi3Error, "logAll", "Scheduled Execution is not supported");
  return NULL;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol,
    fmi3Float64 start, fmi3Boolean stop_defined, fmi3Float64 stop) {
  M *m = c; (void)tol_defined; (void)tol; (void)stop;
  NEED(m, m->mode == INSTANTIATED, "fmi3EnterInitializationMode");
  if (!isfinite(start) || (stop_defined && !(stop >= start))) FAIL(m, "bad start or stop time");
  m->s.t = start; m->mode = INIT; return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
  M *m = c;
  NEED(m, m->mode == INIT, "fmi3ExitInitializationMode");
  if (!(m->s.g > 0) || !(m->s.e >= 0 && m->s.e <= 1) || !(m->s.v_min >= 0))
    FAIL(m, "g must be positive, e in [0, 1], v_min >= 0");
  count_ticks(&m->s);
  m->mode = (m->me || m->event_mode_used) ? EVENT : STEP;
  return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
  M *m = c;
  NEED(m, m->mode == CONTINUOUS || m->mode == STEP || m->mode == EVENT, "fmi3EnterEventMode");
  if (!m->me && !m->event_mode_used) FAIL(m, "fmi3EnterEventMode: event mode is not used");
  m->mode = EVENT; return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) {
  M *m = c;
  NEED(m, m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3Terminate");
  m->mode = TERMINATED; return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c) {
  M *m = c; if (!m || m->fatal) return fmi3Error;
  defaults(&m->s); m->mode = INSTANTIATED; return fmi3OK;
}

/* ---------------------------------------------------------------- getters and setters */

static int known(fmi3ValueReference vr, const fmi3ValueReference *list, int n) {
  for (int i = 0; i < n; i++) if (list[i] == vr) return 1;
  return 0;
}

#define CHECK_VRS(m, call, vrs, n, nValues, allowed, na) do { \
  if (!(m)) return fmi3Error; \
  if ((m)->fatal) return fmi3Error; \
  if ((m)->mode == TERMINATED) FAIL(m, "%s after fmi3Terminate", call); \
  size_t total_ = 0; \
  for (size_t i_ = 0; i_ < (n); i_++) { \
    if (!known((vrs)[i_], allowed, na)) FAIL(m, "%s: unknown value reference %u", call, (vrs)[i_]); \
    total_ += vr_count((vrs)[i_]); } \
  if (total_ != (nValues)) FAIL(m, "%s: %zu values for %zu elements", call, (size_t)(nValues), total_); \
} while (0)

static void derivatives(const State *s, double dx[2]) {
  if (s->resting) { dx[0] = 0; dx[1] = 0; } else { dx[0] = s->v; dx[1] = accel(s); }
}

static const fmi3ValueReference F64[] = {0, 1, 2, 3, 4, 5, 16, 17, 18, 19, 21};

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                          fmi3Float64 values[], size_t nValues) {
  M *m = c; CHECK_VRS(m, "fmi3GetFloat64", vrs, n, nValues, F64, 11);
  const State *s = &m->s; size_t k = 0; double dx[2]; derivatives(s, dx);
  for (size_t i = 0; i < n; i++) switch (vrs[i]) {
    case 0: values[k++] = s->t; break;
    case 1: values[k++] = s->h; values[k++] = s->v; break;
    case 2: values[k++] = dx[0]; values[k++] = dx[1]; break;
    case 3: values[k++] = s->g; break;
    case 4: values[k++] = s->e; break;
    case 5: values[k++] = s->u; break;
    case 16: values[k++] = s->resting ? 1.0 : s->h; break;
    case 17: values[k++] = s->error_at; break;
    case 18: values[k++] = s->discard_at; break;
    case 19: values[k++] = s->fatal_at; break;
    case 21: values[k++] = s->v_min; break;
  }
  return fmi3OK;
}

static const fmi3ValueReference F64_SET[] = {1, 3, 4, 5, 17, 18, 19, 21};

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                          const fmi3Float64 values[], size_t nValues) {
  M *m = c; CHECK_VRS(m, "fmi3SetFloat64", vrs, n, nValues, F64_SET, 8);
  size_t k = 0;
  for (size_t i = 0; i < n; i++) {
    int cnt = vr_count(vrs[i]);
    for (int j = 0; j < cnt; j++)
      if (!isfinite(values[k + j]) && vrs[i] != 17 && vrs[i] != 18 && vrs[i] != 19)
        FAIL(m, "fmi3SetFloat64: value reference %u: %g is not finite", vrs[i], values[k + j]);
    int fixed = vrs[i] == 1 || vrs[i] == 3 || vrs[i] >= 17;
    if (fixed && m->mode != INSTANTIATED && m->mode != INIT)
      FAIL(m, "fmi3SetFloat64: value reference %u can be set only before initialization ends", vrs[i]);
    k += cnt;
  }
  State *s = &m->s; k = 0;
  for (size_t i = 0; i < n; i++) switch (vrs[i]) {
    case 1: s->h = values[k++]; s->v = values[k++]; break;
    case 3: s->g = values[k++]; break;
    case 4: s->e = values[k++]; break;
    case 5: s->u = values[k++]; break;
    case 17: s->error_at = values[k++]; break;
    case 18: s->discard_at = values[k++]; break;
    case 19: s->fatal_at = values[k++]; break;
    case 21: s->v_min = values[k++]; break;
  }
  return fmi3OK;
}

fmi3Status fmi3GetFloat32(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                          fmi3Float32 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {8};
  M *m = c; CHECK_VRS(m, "fmi3GetFloat32", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) values[i] = (float)m->s.h;
  return fmi3OK;
}

fmi3Status fmi3GetInt8(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                       fmi3Int8 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {6};
  M *m = c; CHECK_VRS(m, "fmi3GetInt8", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) values[i] = (fmi3Int8)m->s.gain;
  return fmi3OK;
}

fmi3Status fmi3SetInt8(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                       const fmi3Int8 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {6};
  M *m = c; CHECK_VRS(m, "fmi3SetInt8", vrs, n, nValues, A, 1);
  if (m->me && m->mode == CONTINUOUS) FAIL(m, "fmi3SetInt8: a discrete input is set in event mode");
  for (size_t i = 0; i < n; i++) m->s.gain = values[i];
  return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                        fmi3Int32 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {9, 20};
  M *m = c; CHECK_VRS(m, "fmi3GetInt32", vrs, n, nValues, A, 2);
  for (size_t i = 0; i < n; i++) values[i] = vrs[i] == 9 ? m->s.bounces : m->s.misbehave;
  return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                        const fmi3Int32 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {20};
  M *m = c; CHECK_VRS(m, "fmi3SetInt32", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) m->s.misbehave = values[i];
  return fmi3OK;
}

fmi3Status fmi3GetUInt16(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         fmi3UInt16 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {10};
  M *m = c; CHECK_VRS(m, "fmi3GetUInt16", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) values[i] = (fmi3UInt16)m->s.ticks;
  return fmi3OK;
}

fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         fmi3UInt64 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {13};
  M *m = c; CHECK_VRS(m, "fmi3GetUInt64", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) values[i] = strlen(m->s.label);
  return fmi3OK;
}

fmi3Status fmi3GetUInt8(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                        fmi3UInt8 values[], size_t nValues) {
  static const fmi3ValueReference A[] = {15};
  M *m = c; CHECK_VRS(m, "fmi3GetUInt8", vrs, n, nValues, A, 1);
  unsigned sum = 0;
  for (size_t j = 0; j < m->s.blob_len; j++) sum += m->s.blob[j];
  for (size_t i = 0; i < n; i++) values[i] = (fmi3UInt8)(sum & 0xff);
  return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                          fmi3Boolean values[], size_t nValues) {
  static const fmi3ValueReference A[] = {7, 11};
  M *m = c; CHECK_VRS(m, "fmi3GetBoolean", vrs, n, nValues, A, 2);
  for (size_t i = 0; i < n; i++) values[i] = vrs[i] == 7 ? m->s.enable : m->s.resting;
  return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                          const fmi3Boolean values[], size_t nValues) {
  static const fmi3ValueReference A[] = {7};
  M *m = c; CHECK_VRS(m, "fmi3SetBoolean", vrs, n, nValues, A, 1);
  if (m->me && m->mode == CONTINUOUS) FAIL(m, "fmi3SetBoolean: a discrete input is set in event mode");
  for (size_t i = 0; i < n; i++) m->s.enable = values[i] ? 1 : 0;
  return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         fmi3String values[], size_t nValues) {
  static const fmi3ValueReference A[] = {12};
  M *m = c; CHECK_VRS(m, "fmi3GetString", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) values[i] = m->s.label;
  return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         const fmi3String values[], size_t nValues) {
  static const fmi3ValueReference A[] = {12};
  M *m = c; CHECK_VRS(m, "fmi3SetString", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) {
    if (!values[i] || strlen(values[i]) >= sizeof m->s.label) FAIL(m, "fmi3SetString: NULL or longer than 63 bytes");
    strcpy(m->s.label, values[i]);
  }
  return fmi3OK;
}

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         size_t sizes[], fmi3Binary values[], size_t nValues) {
  static const fmi3ValueReference A[] = {14};
  M *m = c; CHECK_VRS(m, "fmi3GetBinary", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) { values[i] = m->s.blob; sizes[i] = m->s.blob_len; }
  return fmi3OK;
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vrs[], size_t n,
                         const size_t sizes[], const fmi3Binary values[], size_t nValues) {
  static const fmi3ValueReference A[] = {14};
  M *m = c; CHECK_VRS(m, "fmi3SetBinary", vrs, n, nValues, A, 1);
  for (size_t i = 0; i < n; i++) {
    if (sizes[i] > sizeof m->s.blob || (sizes[i] && !values[i])) FAIL(m, "fmi3SetBinary: more than 16 bytes or NULL");
    memcpy(m->s.blob, values[i], sizes[i]); m->s.blob_len = sizes[i];
  }
  return fmi3OK;
}

#define NO_VALUES(T, name) \
  fmi3Status name(fmi3Instance c, const fmi3ValueReference vrs[], size_t n, T values[], size_t nv) { \
    (void)values; (void)nv; M *m = c; if (!m) return fmi3Error; \
    FAIL(m, "%s: unknown value reference %u", #name, n ? vrs[0] : 0u); }
NO_VALUES(const fmi3Float32, fmi3SetFloat32)
NO_VALUES(const fmi3UInt8, fmi3SetUInt8)
NO_VALUES(fmi3Int16, fmi3GetInt16)
NO_VALUES(const fmi3Int16, fmi3SetInt16)
NO_VALUES(const fmi3UInt16, fmi3SetUInt16)
NO_VALUES(fmi3UInt32, fmi3GetUInt32)
NO_VALUES(const fmi3UInt32, fmi3SetUInt32)
NO_VALUES(fmi3Int64, fmi3GetInt64)
NO_VALUES(const fmi3Int64, fmi3SetInt64)
NO_VALUES(const fmi3UInt64, fmi3SetUInt64)

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vrs[], size_t n, fmi3Clock values[]) {
  (void)vrs; (void)n; (void)values; M *m = c; if (!m) return fmi3Error; FAIL(m, "no clocks");
}
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vrs[], size_t n, const fmi3Clock values[]) {
  (void)vrs; (void)n; (void)values; M *m = c; if (!m) return fmi3Error; FAIL(m, "no clocks");
}

/* ---------------------------------------------------------------- unsupported functions */

/* Their arguments are never read. */
#pragma GCC diagnostic ignored "-Wunused-parameter"

#define UNSUPPORTED(name, ...) \
  fmi3Status name(fmi3Instance c, __VA_ARGS__) { M *m = c; if (!m) return fmi3Error; \
    FAIL(m, "%s is not supported", #name); }
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, fmi3ValueReference vr, size_t *n)
UNSUPPORTED(fmi3GetVariableDependencies, fmi3ValueReference d, size_t e[], fmi3ValueReference i[],
            size_t ie[], fmi3DependencyKind k[], size_t n)
UNSUPPORTED(fmi3GetAdjointDerivative, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
            size_t nk, const fmi3Float64 s[], size_t ns, fmi3Float64 o[], size_t no)
UNSUPPORTED(fmi3GetIntervalDecimal, const fmi3ValueReference v[], size_t n, fmi3Float64 i[], fmi3IntervalQualifier q[])
UNSUPPORTED(fmi3GetIntervalFraction, const fmi3ValueReference v[], size_t n, fmi3UInt64 cn[], fmi3UInt64 r[],
            fmi3IntervalQualifier q[])
UNSUPPORTED(fmi3GetShiftDecimal, const fmi3ValueReference v[], size_t n, fmi3Float64 s[])
UNSUPPORTED(fmi3GetShiftFraction, const fmi3ValueReference v[], size_t n, fmi3UInt64 cn[], fmi3UInt64 r[])
UNSUPPORTED(fmi3SetIntervalDecimal, const fmi3ValueReference v[], size_t n, const fmi3Float64 i[])
UNSUPPORTED(fmi3SetIntervalFraction, const fmi3ValueReference v[], size_t n, const fmi3UInt64 cn[], const fmi3UInt64 r[])
UNSUPPORTED(fmi3SetShiftDecimal, const fmi3ValueReference v[], size_t n, const fmi3Float64 s[])
UNSUPPORTED(fmi3SetShiftFraction, const fmi3ValueReference v[], size_t n, const fmi3UInt64 cn[], const fmi3UInt64 r[])
UNSUPPORTED(fmi3GetOutputDerivatives, const fmi3ValueReference v[], size_t n, const fmi3Int32 o[],
            fmi3Float64 val[], size_t nv)
UNSUPPORTED(fmi3ActivateModelPartition, fmi3ValueReference clock, fmi3Float64 t)

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { M *m = c; if (!m) return fmi3Error; FAIL(m, "no structural parameters"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { M *m = c; if (!m) return fmi3Error; FAIL(m, "no structural parameters"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { M *m = c; if (!m) return fmi3Error; FAIL(m, "no clocks"); }

/* ---------------------------------------------------------------- FMU states */

#define STATE_TAG 0x42335331u /* "B3S1" */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
  M *m = c; NEED(m, state != NULL, "fmi3GetFMUState (NULL)");
  if (!*state) { *state = malloc(sizeof(State)); if (!*state) FAIL(m, "out of memory"); }
  memcpy(*state, &m->s, sizeof(State)); return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
  M *m = c; NEED(m, state != NULL, "fmi3SetFMUState (NULL)");
  memcpy(&m->s, state, sizeof(State)); return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
  M *m = c; if (!m) return fmi3Error;
  if (state) { free(*state); *state = NULL; }
  return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) {
  M *m = c; NEED(m, state != NULL && size != NULL, "fmi3SerializedFMUStateSize (NULL)");
  *size = 4 + sizeof(State); return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
  M *m = c; NEED(m, state != NULL && bytes != NULL, "fmi3SerializeFMUState (NULL)");
  if (size != 4 + sizeof(State)) FAIL(m, "fmi3SerializeFMUState: %zu bytes, expected %zu", size, 4 + sizeof(State));
  unsigned tag = STATE_TAG; memcpy(bytes, &tag, 4); memcpy(bytes + 4, state, sizeof(State));
  return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState *state) {
  M *m = c; NEED(m, bytes != NULL && state != NULL, "fmi3DeserializeFMUState (NULL)");
  unsigned tag = 0;
  if (size != 4 + sizeof(State)) FAIL(m, "fmi3DeserializeFMUState: %zu bytes, expected %zu", size, 4 + sizeof(State));
  memcpy(&tag, bytes, 4);
  if (tag != STATE_TAG) FAIL(m, "fmi3DeserializeFMUState: not a bounce3 state");
  State s; memcpy(&s, bytes + 4, sizeof(State));
  if (!isfinite(s.h) || !isfinite(s.v) || !isfinite(s.t) || s.blob_len > sizeof s.blob ||
      memchr(s.label, 0, sizeof s.label) == NULL)
    FAIL(m, "fmi3DeserializeFMUState: the state's values are out of range");
  if (!*state) { *state = malloc(sizeof(State)); if (!*state) FAIL(m, "out of memory"); }
  memcpy(*state, &s, sizeof(State)); return fmi3OK;
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nu,
    const fmi3ValueReference knowns[], size_t nk, const fmi3Float64 seed[], size_t ns,
    fmi3Float64 sensitivity[], size_t nsens) {
  M *m = c; NEED(m, m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3GetDirectionalDerivative");
  size_t ek = 0;
  for (size_t j = 0; j < nk; j++) {
    if (knowns[j] != 1 && knowns[j] != 5) FAIL(m, "fmi3GetDirectionalDerivative: known %u is not x or u", knowns[j]);
    ek += vr_count(knowns[j]);
  }
  if (nu != 1 || unknowns[0] != 2 || nsens != 2 || ns != ek)
    FAIL(m, "fmi3GetDirectionalDerivative: the unknowns must be der(x) (2 values), the seed one value per known element");
  double dh = 0, dv = 0; size_t k = 0;
  for (size_t j = 0; j < nk; j++) {
    if (knowns[j] == 1) { dh += m->s.resting ? 0.0 : seed[k + 1]; k += 2; }
    else { dv += (m->s.resting || !m->s.enable) ? 0.0 : m->s.gain * seed[k]; k += 1; }
  }
  sensitivity[0] = dh; sensitivity[1] = dv; return fmi3OK;
}

/* ---------------------------------------------------------------- events (both interfaces) */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *need_update, fmi3Boolean *terminate,
    fmi3Boolean *nominals_changed, fmi3Boolean *values_changed, fmi3Boolean *next_defined,
    fmi3Float64 *next_time) {
  M *m = c; NEED(m, m->mode == EVENT, "fmi3UpdateDiscreteStates");
  State *s = &m->s; int changed = 0;
  if (s->pending_bounce || (m->me && !s->resting && s->h <= 0.0 && s->v < 0.0)) {
    bounce(s); s->pending_bounce = 0; changed = 1;
    LOG(m, fmi3OK, "bounce %d at t = %.17g", s->bounces, s->t);
  }
  if (m->me && s->resting && accel(s) > 0.0) { s->resting = 0; changed = 1; }
  count_ticks(s);
  *need_update = fmi3False; *terminate = fmi3False; *nominals_changed = fmi3False;
  *values_changed = changed ? fmi3True : fmi3False;
  *next_defined = m->me ? fmi3True : fmi3False;
  *next_time = (s->ticks + 1) * 0.25;
  return fmi3OK;
}

/* ---------------------------------------------------------------- Model Exchange */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
  M *m = c; NEED(m, m->me && m->mode == EVENT, "fmi3EnterContinuousTimeMode");
  m->mode = CONTINUOUS; return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_set, fmi3Boolean *enter,
                                       fmi3Boolean *terminate) {
  M *m = c; (void)no_set; NEED(m, m->me && m->mode == CONTINUOUS, "fmi3CompletedIntegratorStep");
  *enter = fmi3False; *terminate = fmi3False; return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) {
  M *m = c; NEED(m, m->me && (m->mode == CONTINUOUS || m->mode == EVENT), "fmi3SetTime");
  if (!isfinite(t)) FAIL(m, "fmi3SetTime: %g", t);
  m->s.t = t; return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
  M *m = c; NEED(m, m->me && m->mode == CONTINUOUS, "fmi3SetContinuousStates");
  if (n != 2 || !isfinite(x[0]) || !isfinite(x[1])) FAIL(m, "fmi3SetContinuousStates: 2 finite states expected");
  if (!m->s.resting) { m->s.h = x[0]; m->s.v = x[1]; }
  return fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
  M *m = c; NEED(m, m->me && m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3GetContinuousStateDerivatives");
  if (n != 2) FAIL(m, "fmi3GetContinuousStateDerivatives: 2 states, not %zu", n);
  derivatives(&m->s, dx); return fmi3OK;
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
  M *m = c; NEED(m, m->me && m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3GetEventIndicators");
  if (n != 1) FAIL(m, "fmi3GetEventIndicators: 1 indicator, not %zu", n);
  z[0] = m->s.resting ? 1.0 : m->s.h; return fmi3OK;
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  M *m = c; NEED(m, m->me && m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3GetContinuousStates");
  if (n != 2) FAIL(m, "fmi3GetContinuousStates: 2 states, not %zu", n);
  x[0] = m->s.h; x[1] = m->s.v; return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  M *m = c; NEED(m, m->me && m->mode != INSTANTIATED && m->mode != TERMINATED, "fmi3GetNominalsOfContinuousStates");
  if (n != 2) FAIL(m, "fmi3GetNominalsOfContinuousStates: 2 states, not %zu", n);
  x[0] = 1.0; x[1] = 1.0; return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
  M *m = c; if (!m || !n) return fmi3Error; *n = 1; return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
  M *m = c; if (!m || !n) return fmi3Error; *n = 2; return fmi3OK;
}

/* ---------------------------------------------------------------- Co-Simulation */

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
  M *m = c; NEED(m, !m->me && m->event_mode_used && m->mode == EVENT, "fmi3EnterStepMode");
  m->mode = STEP; return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t0, fmi3Float64 h, fmi3Boolean no_set,
    fmi3Boolean *event, fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
  M *m = c; (void)no_set; NEED(m, !m->me && m->mode == STEP, "fmi3DoStep");
  State *s = &m->s;
  *event = fmi3False; *terminate = fmi3False; *early = fmi3False; *last = t0;
  if (!(h > 0) || !isfinite(t0) || fabs(t0 - s->t) > 1e-9 * (1 + fabs(t0)))
    FAIL(m, "fmi3DoStep: communication point %g (the FMU is at %g) and step %g", t0, s->t, h);
  if (s->misbehave == 1) return (fmi3Status)7;
  double t1 = t0 + h;
  if (t1 > s->fatal_at) { m->fatal = 1; LOG(m, fmi3Fatal, "fatal_at %g reached", s->fatal_at); return fmi3Fatal; }
  if (t1 > s->error_at) FAIL(m, "error_at %g reached", s->error_at);
  if (t1 > s->discard_at) { LOG(m, fmi3Discard, "discard_at %g reached", s->discard_at); return fmi3Discard; }
  while (s->t < t1) {
    double a = accel(s), left = t1 - s->t;
    if (s->resting && a > 0.0) s->resting = 0;
    if (s->resting) { s->t = t1; break; }
    double tau = time_to_ground(s->h, s->v, a, left);
    if (tau < 0.0) {
      s->h += s->v * left + 0.5 * a * left * left; s->v += a * left; s->t = t1; break;
    }
    s->v += a * tau; s->h = 0.0; s->t += tau;
    if (m->event_mode_used && m->early_return_allowed) {
      s->pending_bounce = 1; *event = fmi3True; *early = fmi3True; *last = s->t;
      count_ticks(s); return fmi3OK;
    }
    bounce(s);
    if (m->early_return_allowed) { *early = fmi3True; *last = s->t; count_ticks(s); return fmi3OK; }
    if (m->event_mode_used) *event = fmi3True;
  }
  s->t = t1; *last = t1; count_ticks(s);
  if (s->misbehave == 2) *(unsigned char *)terminate = 2;
  return fmi3OK;
}
