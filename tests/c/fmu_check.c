/* fmu_check: a host in plain C that drives one unpacked quadload FMU (FMI 2.0 Co-Simulation)
 * through its whole life, meant to run under valgrind (scripts/valgrind.sh):
 *
 *   - rounds of instantiate / setup / initialize / a flight / terminate / free;
 *   - fmi2Get/Set/FreeFMUstate and fmi2(De)SerializeFMUstate in the middle of each flight, the
 *     rest of the flight flown again from every restored state (it must repeat bit for bit);
 *   - fmi2Reset and the flight again (bit for bit);
 *   - the calls a conforming host never makes, each of which must return fmi2Error (NULL
 *     instance, wrong state, unknown value reference, NaN input, truncated serialized state,
 *     a serialized state whose format tag or GUID has one byte changed, ...);
 *   - instances flown side by side in threads, compared bit for bit with one flown alone.
 *
 *   fmu_check [--rounds R] [--steps S] [--threads T] [--thread-steps S] [--corrupt K]
 *             [--corrupt-byte P] [--verbose] UNPACKED_FMU_DIR
 *
 * --corrupt K changes K more bytes spread over the serialized state, one at a time, and
 * --corrupt-byte P byte P: each must be refused too, which only a state with a checksum can
 * do (without one, most such changes read as another valid state). --verbose prints every
 * message the FMU logs.
 *
 * The variables come from the FMU's own modelDescription.xml: every output is recorded,
 * every parameter is set to its start value. The plant gets rotor thrusts (a flip that makes
 * the cable go slack, then near-hover); a controller gets measured states near the embedded
 * reference (resources/reference.csv, its columns found by the inputs' names), slightly
 * perturbed; any other FMU (a sensor, an estimator) gets a smooth signal on every Real input
 * (near-hover thrusts on F1, F2) and true on every Boolean input but every seventh step.
 * QuadLoadPlant, QuadrotorPlant, LqrTracker, MpcTracker, QuadrotorLqr, QuadrotorMpc and the
 * sensor and estimator FMUs are meant, but nothing here knows more of them than their variable
 * names (a controller: an FMU with a String parameter "reference"; a plant: one whose Real
 * inputs are F1, F2 and external forces F_*).
 *
 * Declares the FMI 2.0 types itself, as tests/data/counter.c does, so it needs no headers.
 * Any check that fails prints one line naming the call and exits with status 1. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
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
#define fmi2True 1
#define fmi2False 0
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
  fmi2CallbackLogger logger;
  void *(*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void *);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
  const char *(*GetTypesPlatform)(void);
  const char *(*GetVersion)(void);
  fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String *);
  fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                               fmi2Boolean, fmi2Boolean);
  void (*FreeInstance)(fmi2Component);
  fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
  fmi2Status (*EnterInitializationMode)(fmi2Component);
  fmi2Status (*ExitInitializationMode)(fmi2Component);
  fmi2Status (*Terminate)(fmi2Component);
  fmi2Status (*Reset)(fmi2Component);
  fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
  fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *);
  fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *);
  fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference *, size_t, fmi2String *);
  fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
  fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
  fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *);
  fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2String *);
  fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
  fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
  fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
  fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
  fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
  fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
  fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference *, size_t,
                                         const fmi2ValueReference *, size_t, const fmi2Real *, fmi2Real *);
  fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *,
                                        const fmi2Real *);
  fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *,
                                         fmi2Real *);
  fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
  fmi2Status (*CancelStep)(fmi2Component);
  fmi2Status (*GetStatus)(fmi2Component, fmi2StatusKind, fmi2Status *);
  fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);
  fmi2Status (*GetIntegerStatus)(fmi2Component, fmi2StatusKind, fmi2Integer *);
  fmi2Status (*GetBooleanStatus)(fmi2Component, fmi2StatusKind, fmi2Boolean *);
  fmi2Status (*GetStringStatus)(fmi2Component, fmi2StatusKind, fmi2String *);
} Api;

enum { T_REAL, T_INTEGER, T_BOOLEAN, T_STRING };
enum { C_INPUT, C_OUTPUT, C_PARAMETER, C_OTHER };

typedef struct {
  char name[64];
  fmi2ValueReference vr;
  int type, causality;
  char start[256];
  int has_start;
} Var;

#define MAX_VARS 128
#define H 0.01          /* communication step: the controllers' default sample period */
#define BAD_VR 999999u  /* a value reference no quadload FMU uses */

typedef struct {
  void *lib;
  Api api;
  char dir[PATH_MAX];
  char uri[3 * PATH_MAX + 32];
  char guid[128];
  char model[64];
  Var vars[MAX_VARS];
  int n_vars;
  /* The measured states (controllers), rotor thrusts (plant) or every Real input (others) set
   * before each step, and the Boolean inputs (others). */
  fmi2ValueReference in[16], in_bool[8];
  const char *in_names[16];
  int n_in, n_in_bool;
  int is_controller, is_signals;
  /* It declares Model Exchange too (then fmi2ModelExchange instances are valid). */
  int has_model_exchange;
  /* Its Co-Simulation interface provides directional derivatives. */
  int provides_directional_derivative;
  /* Recorded outputs; qp_solve_time (wall-clock time) is not among them. */
  fmi2ValueReference out_real[32], out_int[8], out_bool[8];
  int n_out_real, n_out_int, n_out_bool;
  const char *out_names[48]; /* in the order recorded: Reals, Integers, Booleans */
  /* The reference table: rows of time and the measured states (the controller's Real inputs,
   * in the description's order, found in the table by name). */
  double (*ref)[17];
  int ref_rows;
} Fmu;

/* What the logger saw for one instance: its component environment. */
typedef struct {
  char label[96];
  unsigned long messages, errors, refusals;
  char last[1100];
} Ctx;

typedef struct {
  double *v;
  size_t n, cap;
} Trace;

static const Fmu *g_fmu; /* for messages only */
static int g_verbose;

static void die(const char *fmt, ...) {
  va_list ap;
  char msg[2048];
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  fprintf(stderr, "fmu_check: %s: FAILED: %s\n", g_fmu ? g_fmu->model : "?", msg);
  fflush(stderr);
  exit(1);
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
  Ctx *ctx = env;
  va_list ap;
  char buf[1024];
  va_start(ap, message);
  vsnprintf(buf, sizeof buf, message ? message : "", ap);
  va_end(ap);
  if (!ctx) die("the logger got a NULL componentEnvironment (instance %s)", instance ? instance : "NULL");
  ctx->messages++;
  if (status >= fmi2Error) ctx->errors++;
  snprintf(ctx->last, sizeof ctx->last, "[%.64s] %s", category ? category : "NULL", buf);
  if (g_verbose) fprintf(stderr, "  log %s %d %s: %s\n", instance ? instance : "NULL", status, category, buf);
}

static const char *status_name(fmi2Status s) {
  static const char *names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
  return (s >= 0 && s <= fmi2Pending) ? names[s] : "(not a status)";
}

/* A call that must succeed. */
#define OK(ctx, call)                                                                                    \
  do {                                                                                                   \
    fmi2Status s_ = (call);                                                                              \
    if (s_ != fmi2OK)                                                                                    \
      die("%s: %s returned %s (line %d); last message: %s", (ctx)->label, #call, status_name(s_), __LINE__, \
          (ctx)->last);                                                                                  \
  } while (0)

/* A call that must be refused with fmi2Error and an error message through the logger. */
#define REFUSED(ctx, call)                                                                                \
  do {                                                                                                    \
    unsigned long e_ = (ctx)->errors;                                                                     \
    fmi2Status s_ = (call);                                                                               \
    if (s_ != fmi2Error)                                                                                  \
      die("%s: %s returned %s, expected fmi2Error (line %d)", (ctx)->label, #call, status_name(s_), __LINE__); \
    if ((ctx)->errors == e_) die("%s: %s returned fmi2Error but logged no error (line %d)", (ctx)->label, #call, __LINE__); \
    (ctx)->refusals++;                                                                                    \
  } while (0)

/* A call on a NULL instance: no logger can be reached, so only the status is checked. */
#define NULL_REFUSED(call)                                                                               \
  do {                                                                                                   \
    fmi2Status s_ = (call);                                                                              \
    if (s_ != fmi2Error) die("%s on a NULL instance returned %s, expected fmi2Error", #call, status_name(s_)); \
  } while (0)

static void push(Trace *t, double x) {
  if (t->n == t->cap) {
    t->cap = t->cap ? 2 * t->cap : 1024;
    t->v = realloc(t->v, t->cap * sizeof *t->v);
    if (!t->v) die("out of memory");
  }
  t->v[t->n++] = x;
}

/* ---- modelDescription.xml, just enough of it ---- */

static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  size_t cap = 1 << 16, n = 0, r;
  char *buf = malloc(cap + 1);
  if (!buf) die("out of memory");
  while ((r = fread(buf + n, 1, cap - n, f)) > 0) {
    n += r;
    if (n == cap && !(buf = realloc(buf, (cap *= 2) + 1))) die("out of memory");
  }
  fclose(f);
  buf[n] = 0;
  return buf;
}

/* The value of attribute `name` in the tag [tag, end), or 0. */
static int attr(const char *tag, const char *end, const char *name, char *out, size_t n) {
  char key[64];
  snprintf(key, sizeof key, " %s=\"", name);
  const char *p = strstr(tag, key);
  if (!p || p >= end) return 0;
  const char *v = p + strlen(key), *q = strchr(v, '"');
  if (!q || q > end || (size_t)(q - v) >= n) return 0;
  memcpy(out, v, q - v);
  out[q - v] = 0;
  return 1;
}

static void parse_description(Fmu *f) {
  char path[PATH_MAX + 64], buf[256];
  snprintf(path, sizeof path, "%s/modelDescription.xml", f->dir);
  char *xml = read_file(path);
  if (!xml) die("cannot read %s", path);
  const char *root = strstr(xml, "<fmiModelDescription");
  const char *cs = strstr(xml, "<CoSimulation");
  if (!root || !cs) die("%s: no fmiModelDescription or CoSimulation element", path);
  f->has_model_exchange = strstr(xml, "<ModelExchange") != NULL;
  if (attr(cs, strchr(cs, '>'), "providesDirectionalDerivative", buf, sizeof buf))
    f->provides_directional_derivative = !strcmp(buf, "true");
  if (!attr(root, strchr(root, '>'), "guid", f->guid, sizeof f->guid)) die("%s: no guid", path);
  if (!attr(cs, strchr(cs, '>'), "modelIdentifier", f->model, sizeof f->model)) die("%s: no modelIdentifier", path);
  for (const char *p = xml; (p = strstr(p, "<ScalarVariable")); p++) {
    const char *tag_end = strchr(p, '>'), *end = strstr(p, "</ScalarVariable>");
    if (!tag_end || !end) die("%s: unterminated ScalarVariable", path);
    if (f->n_vars == MAX_VARS) die("%s: more than %d variables", path, MAX_VARS);
    Var *v = &f->vars[f->n_vars++];
    if (!attr(p, tag_end, "name", v->name, sizeof v->name) || !attr(p, tag_end, "valueReference", buf, sizeof buf))
      die("%s: a ScalarVariable without name or valueReference", path);
    v->vr = (fmi2ValueReference)strtoul(buf, NULL, 10);
    v->causality = C_OTHER;
    if (attr(p, tag_end, "causality", buf, sizeof buf))
      v->causality = !strcmp(buf, "input") ? C_INPUT : !strcmp(buf, "output") ? C_OUTPUT
                   : !strcmp(buf, "parameter") ? C_PARAMETER : C_OTHER;
    static const char *types[] = {"<Real", "<Integer", "<Boolean", "<String"};
    const char *type_tag = NULL;
    for (int t = 0; t < 4; t++) {
      const char *q = strstr(tag_end, types[t]);
      if (q && q < end && (!type_tag || q < type_tag)) type_tag = q, v->type = t;
    }
    if (!type_tag) die("%s: %s has no type", path, v->name);
    v->has_start = attr(type_tag - 1, strchr(type_tag, '>'), "start", v->start, sizeof v->start);
  }
  free(xml);
}

static const Var *var(const Fmu *f, const char *name) {
  for (int i = 0; i < f->n_vars; i++)
    if (!strcmp(f->vars[i].name, name)) return &f->vars[i];
  return NULL;
}

#define MAX_COLUMNS 32

/* resources/reference.csv: for each row, the time (column "time") and the column of each
 * measured state, found by the input's name in the header. An input named as an estimator's
 * output (`*_est`: its force and mass error) has no column: it reads 0 there (then the
 * perturbation of inputs_at). */
static void read_reference(Fmu *f) {
  char path[PATH_MAX + 64];
  snprintf(path, sizeof path, "%s/resources/reference.csv", f->dir);
  char *text = read_file(path);
  if (!text) die("%s is missing: package the controllers with `quadload fmu --reference FILE`", path);
  char *line = strchr(text, '\n');
  if (!line) die("%s has no rows", path);
  *line = 0;
  /* column[0]: time; column[1 + s]: state s. */
  int column[17], n_columns = 0;
  for (int s = 0; s <= f->n_in; s++) column[s] = -1;
  for (char *name = text, *end; name; name = end ? end + 1 : NULL, n_columns++) {
    end = strchr(name, ',');
    if (end) *end = 0;
    if (!strcmp(name, "time")) column[0] = n_columns;
    for (int s = 0; s < f->n_in; s++)
      if (!strcmp(name, f->in_names[s])) column[1 + s] = n_columns;
  }
  if (n_columns > MAX_COLUMNS) die("%s: more than %d columns", path, MAX_COLUMNS);
  for (int s = 0; s <= f->n_in; s++) {
    const char *name = s ? f->in_names[s - 1] : "time";
    size_t n = strlen(name);
    int estimated = s && n > 4 && !strcmp(name + n - 4, "_est");
    if (column[s] < 0 && !estimated) die("%s: no column %s", path, name);
  }
  int cap = 0;
  while (line && *++line) {
    if (f->ref_rows == cap) {
      cap = cap ? 2 * cap : 64;
      f->ref = realloc(f->ref, cap * sizeof *f->ref);
      if (!f->ref) die("out of memory");
    }
    double row[MAX_COLUMNS];
    char *p = line;
    for (int c = 0; c < n_columns; c++) {
      row[c] = strtod(p, &p);
      if (c + 1 < n_columns && *p != ',') die("%s: row %d has fewer than %d columns", path, f->ref_rows + 1, n_columns);
      p++;
    }
    for (int s = 0; s <= f->n_in; s++) f->ref[f->ref_rows][s] = column[s] < 0 ? 0.0 : row[column[s]];
    f->ref_rows++;
    line = strchr(line, '\n');
  }
  free(text);
  if (f->ref_rows < 2) die("%s has fewer than two rows", path);
}

static void load(Fmu *f, const char *dir) {
  if (!realpath(dir, f->dir)) die("no such folder %s", dir);
  parse_description(f);
  /* file:// URI of resources/, percent-encoding all but unreserved characters and '/'. */
  char *u = f->uri + sprintf(f->uri, "file://");
  for (const unsigned char *p = (const unsigned char *)f->dir; *p; p++)
    u += (strchr("/-._~", *p) || (*p >= '0' && *p <= '9') || ((*p | 32) >= 'a' && (*p | 32) <= 'z'))
             ? sprintf(u, "%c", *p) : sprintf(u, "%%%02X", *p);
  strcat(u, "/resources");
  char so[PATH_MAX + 128];
  snprintf(so, sizeof so, "%s/binaries/linux64/%s.so", f->dir, f->model);
  f->lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
  if (!f->lib) die("dlopen %s: %s", so, dlerror());
  struct { const char *name; void **fn; } syms[] = {
#define S(x) {"fmi2" #x, (void **)&f->api.x}
    S(GetTypesPlatform), S(GetVersion), S(SetDebugLogging), S(Instantiate), S(FreeInstance),
    S(SetupExperiment), S(EnterInitializationMode), S(ExitInitializationMode), S(Terminate), S(Reset),
    S(GetReal), S(GetInteger), S(GetBoolean), S(GetString), S(SetReal), S(SetInteger), S(SetBoolean),
    S(SetString), S(GetFMUstate), S(SetFMUstate), S(FreeFMUstate), S(SerializedFMUstateSize),
    S(SerializeFMUstate), S(DeSerializeFMUstate), S(GetDirectionalDerivative), S(SetRealInputDerivatives),
    S(GetRealOutputDerivatives), S(DoStep), S(CancelStep), S(GetStatus), S(GetRealStatus),
    S(GetIntegerStatus), S(GetBooleanStatus), S(GetStringStatus),
#undef S
  };
  for (size_t i = 0; i < sizeof syms / sizeof *syms; i++)
    if (!(*syms[i].fn = dlsym(f->lib, syms[i].name))) die("%s does not export %s", so, syms[i].name);
  if (strcmp(f->api.GetVersion(), "2.0") || strcmp(f->api.GetTypesPlatform(), "default"))
    die("fmi2GetVersion/fmi2GetTypesPlatform: %s/%s", f->api.GetVersion(), f->api.GetTypesPlatform());

  /* A controller's inputs are measured states; a plant's are the rotor thrusts (its external
   * forces F_* left at their start); any other FMU's are all driven. */
  const Var *reference = var(f, "reference");
  f->is_controller = reference && reference->causality == C_PARAMETER && reference->type == T_STRING;
  for (int i = 0; i < f->n_vars && !f->is_controller; i++) {
    const Var *v = &f->vars[i];
    if (v->causality == C_INPUT && (v->type != T_REAL || (strcmp(v->name, "F1") && strcmp(v->name, "F2") &&
                                                          strncmp(v->name, "F_", 2))))
      f->is_signals = 1;
  }
  for (int i = 0; i < f->n_vars; i++) {
    const Var *v = &f->vars[i];
    if (v->causality != C_OUTPUT || !strcmp(v->name, "qp_solve_time")) continue;
    if (v->type == T_REAL && f->n_out_real < 32) f->out_real[f->n_out_real++] = v->vr;
    if (v->type == T_INTEGER && f->n_out_int < 8) f->out_int[f->n_out_int++] = v->vr;
    if (v->type == T_BOOLEAN && f->n_out_bool < 8) f->out_bool[f->n_out_bool++] = v->vr;
  }
  int o = 0;
  for (int t = T_REAL; t <= T_BOOLEAN; t++)
    for (int i = 0; i < f->n_vars; i++)
      if (f->vars[i].causality == C_OUTPUT && f->vars[i].type == t && strcmp(f->vars[i].name, "qp_solve_time"))
        f->out_names[o++] = f->vars[i].name;
  if (f->is_controller) {
    for (int i = 0; i < f->n_vars; i++) {
      const Var *v = &f->vars[i];
      if (v->causality != C_INPUT) continue;
      if (v->type != T_REAL || f->n_in == 16) die("input %s: expected at most 16 Real inputs", v->name);
      f->in_names[f->n_in] = v->name;
      f->in[f->n_in++] = v->vr;
    }
    if (!f->n_in) die("a controller without inputs");
    read_reference(f);
  } else if (f->is_signals) {
    for (int i = 0; i < f->n_vars; i++) {
      const Var *v = &f->vars[i];
      if (v->causality != C_INPUT) continue;
      if (v->type == T_REAL) {
        if (f->n_in == 16) die("input %s: expected at most 16 Real inputs", v->name);
        f->in_names[f->n_in] = v->name;
        f->in[f->n_in++] = v->vr;
      } else if (v->type == T_BOOLEAN) {
        if (f->n_in_bool == 8) die("input %s: expected at most 8 Boolean inputs", v->name);
        f->in_bool[f->n_in_bool++] = v->vr;
      } else {
        die("input %s: expected Real or Boolean inputs", v->name);
      }
    }
  } else {
    const Var *a = var(f, "F1"), *b = var(f, "F2");
    if (!a || !b || a->causality != C_INPUT || b->causality != C_INPUT) die("no inputs F1, F2");
    f->in[f->n_in++] = a->vr;
    f->in[f->n_in++] = b->vr;
  }
  if (!f->n_out_real) die("no Real outputs");
}

/* ---- one flight ---- */

/* Inputs before step k. The plant: a flip (the cable goes slack and snaps taut again), then
 * near-hover thrusts. A controller: the reference's states at t = k H, perturbed a little. */
static void inputs_at(const Fmu *f, int k, double *x) {
  if (f->is_signals) {
    for (int s = 0; s < f->n_in; s++) {
      const char *name = f->in_names[s];
      x[s] = !strcmp(name, "F1")   ? 2.8449 + 0.2 * sin(0.05 * k)
             : !strcmp(name, "F2") ? 2.8449 + 0.2 * sin(0.05 * k + 0.5)
                                   : 0.01 * sin(0.3 * k + 1.7 * s) + 0.002 * s;
    }
    return;
  }
  if (!f->is_controller) {
    if (k < 12) x[0] = 0.0, x[1] = 4.0;
    else if (k < 24) x[0] = 4.0, x[1] = 0.0;
    else x[0] = 2.8449 + 0.2 * sin(0.05 * k), x[1] = 2.8449 + 0.2 * sin(0.05 * k + 0.5);
    return;
  }
  double t = k * H;
  int j = 0;
  while (j + 2 < f->ref_rows && f->ref[j + 1][0] <= t) j++;
  double w = (t - f->ref[j][0]) / (f->ref[j + 1][0] - f->ref[j][0]);
  if (w > 1.0) w = 1.0;
  for (int s = 0; s < f->n_in; s++)
    x[s] = (1.0 - w) * f->ref[j][s + 1] + w * f->ref[j + 1][s + 1] + 0.005 * sin(0.3 * k + 1.7 * s);
}

static int per_step(const Fmu *f) { return f->n_out_real + f->n_out_int + f->n_out_bool; }

/* Steps k0 .. k1-1 of the flight: set the inputs, record every output, step. */
static void fly(const Fmu *f, Ctx *ctx, fmi2Component c, int k0, int k1, Trace *tr) {
  const Api *a = &f->api;
  double x[16], r[32];
  fmi2Integer n[8];
  fmi2Boolean b[8];
  for (int k = k0; k < k1; k++) {
    inputs_at(f, k, x);
    OK(ctx, a->SetReal(c, f->in, f->n_in, x));
    if (f->n_in_bool) {
      fmi2Boolean flags[8];
      for (int i = 0; i < f->n_in_bool; i++) flags[i] = k % 7 != 6;
      OK(ctx, a->SetBoolean(c, f->in_bool, f->n_in_bool, flags));
    }
    OK(ctx, a->GetReal(c, f->out_real, f->n_out_real, r));
    for (int i = 0; i < f->n_out_real; i++) push(tr, r[i]);
    if (f->n_out_int) OK(ctx, a->GetInteger(c, f->out_int, f->n_out_int, n));
    for (int i = 0; i < f->n_out_int; i++) push(tr, n[i]);
    if (f->n_out_bool) OK(ctx, a->GetBoolean(c, f->out_bool, f->n_out_bool, b));
    for (int i = 0; i < f->n_out_bool; i++) push(tr, b[i]);
    OK(ctx, a->DoStep(c, k * H, H, fmi2False));
  }
}

/* Steps [from, from + steps) of `a` against steps [0, steps) of `b`, bit for bit. */
static void same(const Fmu *f, const char *what, const Trace *a, int from, const Trace *b, int steps) {
  size_t m = per_step(f), off = (size_t)from * m, n = (size_t)steps * m;
  if (a->n < off + n || b->n < n) die("%s: %zu and %zu values recorded, %zu compared", what, a->n, b->n, n);
  for (size_t i = 0; i < n; i++)
    if (memcmp(&a->v[off + i], &b->v[i], sizeof(double)))
      die("%s: %s differs at step %zu: %.17g against %.17g", what, f->out_names[i % m], from + i / m,
          a->v[off + i], b->v[i]);
}

static fmi2Component instantiate(const Fmu *f, Ctx *ctx, fmi2CallbackFunctions *cb, fmi2Boolean logging) {
  *cb = (fmi2CallbackFunctions){logger, NULL, NULL, NULL, ctx};
  fmi2Component c = f->api.Instantiate(ctx->label, fmi2CoSimulation, f->guid, f->uri, cb, fmi2False, logging);
  if (!c) die("%s: fmi2Instantiate returned NULL; last message: %s", ctx->label, ctx->last);
  return c;
}

/* Setup, initialization mode with every parameter set to its start value (and read back),
 * the first measurement of a controller, exit. `checks`: also the calls refused before. */
static void initialize(const Fmu *f, Ctx *ctx, fmi2Component c, int checks) {
  const Api *a = &f->api;
  if (f->is_controller) OK(ctx, a->SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 100.0));
  else OK(ctx, a->SetupExperiment(c, fmi2True, 1e-6, 0.0, fmi2True, 100.0));
  if (checks) {
    REFUSED(ctx, a->ExitInitializationMode(c));
    REFUSED(ctx, a->DoStep(c, 0.0, H, fmi2False));
  }
  OK(ctx, a->EnterInitializationMode(c));
  if (checks) REFUSED(ctx, a->EnterInitializationMode(c));
  for (int i = 0; i < f->n_vars; i++) {
    const Var *v = &f->vars[i];
    if (v->causality != C_PARAMETER || !v->has_start) continue;
    if (v->type == T_REAL) {
      double x = strtod(v->start, NULL), y;
      OK(ctx, a->SetReal(c, &v->vr, 1, &x));
      OK(ctx, a->GetReal(c, &v->vr, 1, &y));
      if (x != y) die("%s: %s set to %.17g reads back %.17g", ctx->label, v->name, x, y);
    } else if (v->type == T_INTEGER) {
      fmi2Integer x = atoi(v->start), y;
      OK(ctx, a->SetInteger(c, &v->vr, 1, &x));
      OK(ctx, a->GetInteger(c, &v->vr, 1, &y));
      if (x != y) die("%s: %s set to %d reads back %d", ctx->label, v->name, x, y);
    } else if (v->type == T_BOOLEAN) {
      fmi2Boolean x = !strcmp(v->start, "true"), y;
      OK(ctx, a->SetBoolean(c, &v->vr, 1, &x));
      OK(ctx, a->GetBoolean(c, &v->vr, 1, &y));
      if (x != y) die("%s: %s set to %d reads back %d", ctx->label, v->name, x, y);
    } else {
      fmi2String x = v->start, y = NULL;
      OK(ctx, a->SetString(c, &v->vr, 1, &x));
      OK(ctx, a->GetString(c, &v->vr, 1, &y));
      if (!y || strcmp(x, y)) die("%s: %s set to \"%s\" reads back \"%s\"", ctx->label, v->name, x, y ? y : "NULL");
    }
  }
  if (f->is_controller || f->is_signals) {
    double x[16];
    inputs_at(f, 0, x);
    OK(ctx, a->SetReal(c, f->in, f->n_in, x));
  }
  OK(ctx, a->ExitInitializationMode(c));
}

/* A flight with nothing else: instantiate, initialize, fly, terminate, free. */
static void plain_flight(const Fmu *f, const char *label, int steps, Trace *tr) {
  Ctx ctx = {0};
  fmi2CallbackFunctions cb;
  snprintf(ctx.label, sizeof ctx.label, "%s", label);
  fmi2Component c = instantiate(f, &ctx, &cb, fmi2False);
  initialize(f, &ctx, c, 0);
  fly(f, &ctx, c, 0, steps, tr);
  OK(&ctx, f->api.Terminate(c));
  f->api.FreeInstance(c);
}

/* ---- what must be refused ---- */

/* One byte of a serialized state changed: it must be refused. */
static void changed_byte_refused(const Fmu *f, Ctx *ctx, fmi2Component c, fmi2Byte *copy, size_t size, size_t p) {
  fmi2FMUstate t = NULL;
  unsigned long e = ctx->errors;
  if (g_verbose) fprintf(stderr, "  %s: byte %zu of %zu changed\n", ctx->label, p, size);
  copy[p] ^= 1;
  fmi2Status s = f->api.DeSerializeFMUstate(c, copy, size, &t);
  copy[p] ^= 1;
  if (s != fmi2Error || ctx->errors == e || t)
    die("%s: fmi2DeSerializeFMUstate of the state with byte %zu of %zu changed returned %s%s", ctx->label, p, size,
        status_name(s), s == fmi2Error ? " without a message or with a state" : ", expected fmi2Error");
  ctx->refusals++;
}

/* Bad serialized states; `good` is the state the instance is left in. `spread` more bytes,
 * spread over the whole buffer, are changed one at a time (and `only`, if >= 0). */
static void bad_states(const Fmu *f, Ctx *ctx, fmi2Component c, const fmi2Byte *bytes, size_t size,
                       fmi2FMUstate good, int spread, long only) {
  const Api *a = &f->api;
  fmi2FMUstate t = NULL;
  size_t n;
  REFUSED(ctx, a->DeSerializeFMUstate(c, bytes, size - 1, &t));
  REFUSED(ctx, a->DeSerializeFMUstate(c, bytes, size / 2, &t));
  REFUSED(ctx, a->DeSerializeFMUstate(c, bytes, 8, &t));
  REFUSED(ctx, a->DeSerializeFMUstate(c, bytes, 0, &t));
  REFUSED(ctx, a->DeSerializeFMUstate(c, NULL, size, &t));
  REFUSED(ctx, a->DeSerializeFMUstate(c, bytes, size, NULL));
  if (t) die("%s: a refused fmi2DeSerializeFMUstate handed out a state", ctx->label);
  fmi2Byte *copy = malloc(size + 1);
  if (!copy) die("out of memory");
  memcpy(copy, bytes, size);
  copy[size] = 0;
  REFUSED(ctx, a->DeSerializeFMUstate(c, copy, size + 1, &t)); /* a trailing byte */
  /* The first bytes are the format's tag and the FMU's GUID: refused with or without a
   * checksum. Any other byte changed needs a checksum to be told from another valid state. */
  changed_byte_refused(f, ctx, c, copy, size, 0);
  changed_byte_refused(f, ctx, c, copy, size, 12);
  for (int i = 0; i < spread; i++)
    changed_byte_refused(f, ctx, c, copy, size, spread > 1 ? (size - 1) * (size_t)i / (size_t)(spread - 1) : size / 2);
  if (only >= (long)size) die("%s: --corrupt-byte %ld is past the %zu-byte state", ctx->label, only, size);
  if (only >= 0) changed_byte_refused(f, ctx, c, copy, size, (size_t)only);
  free(copy);
  OK(ctx, a->SetFMUstate(c, good));
  REFUSED(ctx, a->SetFMUstate(c, NULL));
  REFUSED(ctx, a->GetFMUstate(c, NULL));
  REFUSED(ctx, a->SerializedFMUstateSize(c, good, NULL));
  REFUSED(ctx, a->SerializedFMUstateSize(c, NULL, &n));
  fmi2Byte scratch[16];
  REFUSED(ctx, a->SerializeFMUstate(c, NULL, scratch, sizeof scratch));
}

/* Every function on a NULL instance. */
static void null_instance(const Fmu *f) {
  const Api *a = &f->api;
  fmi2ValueReference vr = 0;
  double r = 0.0;
  fmi2Integer n = 0;
  fmi2Boolean b = 0;
  fmi2String s = "";
  fmi2FMUstate st = NULL;
  size_t size = 0;
  fmi2Byte byte = 0;
  fmi2Status status;
  NULL_REFUSED(a->SetDebugLogging(NULL, fmi2True, 0, NULL));
  NULL_REFUSED(a->SetupExperiment(NULL, fmi2False, 0.0, 0.0, fmi2False, 0.0));
  NULL_REFUSED(a->EnterInitializationMode(NULL));
  NULL_REFUSED(a->ExitInitializationMode(NULL));
  NULL_REFUSED(a->Terminate(NULL));
  NULL_REFUSED(a->Reset(NULL));
  NULL_REFUSED(a->GetReal(NULL, &vr, 1, &r));
  NULL_REFUSED(a->GetInteger(NULL, &vr, 1, &n));
  NULL_REFUSED(a->GetBoolean(NULL, &vr, 1, &b));
  NULL_REFUSED(a->GetString(NULL, &vr, 1, &s));
  NULL_REFUSED(a->SetReal(NULL, &vr, 1, &r));
  NULL_REFUSED(a->SetInteger(NULL, &vr, 1, &n));
  NULL_REFUSED(a->SetBoolean(NULL, &vr, 1, &b));
  NULL_REFUSED(a->SetString(NULL, &vr, 1, &s));
  NULL_REFUSED(a->GetFMUstate(NULL, &st));
  NULL_REFUSED(a->SetFMUstate(NULL, st));
  NULL_REFUSED(a->FreeFMUstate(NULL, &st));
  NULL_REFUSED(a->SerializedFMUstateSize(NULL, st, &size));
  NULL_REFUSED(a->SerializeFMUstate(NULL, st, &byte, 1));
  NULL_REFUSED(a->DeSerializeFMUstate(NULL, &byte, 1, &st));
  NULL_REFUSED(a->GetDirectionalDerivative(NULL, &vr, 1, &vr, 1, &r, &r));
  NULL_REFUSED(a->SetRealInputDerivatives(NULL, &vr, 1, &n, &r));
  NULL_REFUSED(a->GetRealOutputDerivatives(NULL, &vr, 1, &n, &r));
  NULL_REFUSED(a->DoStep(NULL, 0.0, H, fmi2False));
  NULL_REFUSED(a->CancelStep(NULL));
  NULL_REFUSED(a->GetStatus(NULL, fmi2DoStepStatus, &status));
  NULL_REFUSED(a->GetRealStatus(NULL, fmi2LastSuccessfulTime, &r));
  NULL_REFUSED(a->GetIntegerStatus(NULL, fmi2DoStepStatus, &n));
  NULL_REFUSED(a->GetBooleanStatus(NULL, fmi2Terminated, &b));
  NULL_REFUSED(a->GetStringStatus(NULL, fmi2PendingStatus, &s));
  if (st) die("a call on a NULL instance handed out a state");
  a->FreeInstance(NULL);
}

/* fmi2Instantiate with a wrong argument must return NULL. */
static void bad_instantiations(const Fmu *f) {
  const Api *a = &f->api;
  Ctx ctx = {0};
  fmi2CallbackFunctions cb = {logger, NULL, NULL, NULL, &ctx};
  snprintf(ctx.label, sizeof ctx.label, "fmu_check-bad-instantiate");
  struct { const char *what, *name; fmi2Type type; const char *guid, *uri; const fmi2CallbackFunctions *cb; } bad[] = {
      {"a wrong GUID", ctx.label, fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}", f->uri, &cb},
      {"Model Exchange", ctx.label, fmi2ModelExchange, f->guid, f->uri, &cb},
      {"a NULL instance name", NULL, fmi2CoSimulation, f->guid, f->uri, &cb},
      {"an empty instance name", "", fmi2CoSimulation, f->guid, f->uri, &cb},
      {"a NULL GUID", ctx.label, fmi2CoSimulation, NULL, f->uri, &cb},
      {"an http: resource location", ctx.label, fmi2CoSimulation, f->guid, "http://example.invalid/r", &cb},
      {"NULL callback functions", ctx.label, fmi2CoSimulation, f->guid, f->uri, NULL},
  };
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
    if (bad[i].type == fmi2ModelExchange && f->has_model_exchange) continue;
    unsigned long e = ctx.errors;
    fmi2Component c = a->Instantiate(bad[i].name, bad[i].type, bad[i].guid, bad[i].uri, bad[i].cb, fmi2False, fmi2False);
    if (c) die("fmi2Instantiate with %s returned an instance", bad[i].what);
    if (bad[i].cb && ctx.errors == e) die("fmi2Instantiate with %s logged no error", bad[i].what);
  }
}

/* The calls refused while an instance is stepping at step k. */
static void bad_calls(const Fmu *f, Ctx *ctx, fmi2Component c, int k) {
  const Api *a = &f->api;
  const double t = k * H, nan = NAN, inf = INFINITY, minus_inf = -INFINITY;
  fmi2ValueReference bad = BAD_VR, two[2] = {f->out_real[0], BAD_VR};
  double r[2] = {0.0, 0.0};
  fmi2Integer n = 0, order = 1;
  fmi2Boolean b = 0;
  fmi2String s = "";
  fmi2Status st;
  REFUSED(ctx, a->SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
  REFUSED(ctx, a->EnterInitializationMode(c));
  REFUSED(ctx, a->ExitInitializationMode(c));
  REFUSED(ctx, a->DoStep(c, t + 1.0, H, fmi2False));
  REFUSED(ctx, a->DoStep(c, t, 0.0, fmi2False));
  REFUSED(ctx, a->DoStep(c, t, -H, fmi2False));
  REFUSED(ctx, a->DoStep(c, t, nan, fmi2False));
  REFUSED(ctx, a->DoStep(c, nan, H, fmi2False));
  REFUSED(ctx, a->DoStep(c, t, 1000.0, fmi2False)); /* past the stop time 100 */
  REFUSED(ctx, a->GetReal(c, &bad, 1, r));
  REFUSED(ctx, a->GetReal(c, two, 2, r));
  REFUSED(ctx, a->SetReal(c, &bad, 1, r));
  REFUSED(ctx, a->GetInteger(c, &bad, 1, &n));
  REFUSED(ctx, a->SetInteger(c, &bad, 1, &n));
  REFUSED(ctx, a->GetBoolean(c, &bad, 1, &b));
  REFUSED(ctx, a->SetBoolean(c, &bad, 1, &b));
  REFUSED(ctx, a->GetString(c, &bad, 1, &s));
  REFUSED(ctx, a->SetString(c, &bad, 1, &s));
  REFUSED(ctx, a->GetReal(c, f->out_real, 1, NULL));
  REFUSED(ctx, a->GetReal(c, NULL, 1, r));
  REFUSED(ctx, a->SetReal(c, f->in, 1, &nan));
  REFUSED(ctx, a->SetReal(c, f->in, 1, &inf));
  REFUSED(ctx, a->SetReal(c, f->in, 1, &minus_inf));
  REFUSED(ctx, a->SetReal(c, f->out_real, 1, r)); /* an output */
  for (int i = 0; i < f->n_vars; i++) /* a fixed parameter while stepping */
    if (f->vars[i].causality == C_PARAMETER && f->vars[i].type == T_REAL) {
      double x = strtod(f->vars[i].start, NULL);
      REFUSED(ctx, a->SetReal(c, &f->vars[i].vr, 1, &x));
      break;
    }
  REFUSED(ctx, a->SetDebugLogging(c, fmi2True, 1, (fmi2String[]){"noSuchCategory"}));
  REFUSED(ctx, a->SetDebugLogging(c, fmi2True, 1, (fmi2String[]){NULL}));
  if (f->provides_directional_derivative) {
    OK(ctx, a->GetDirectionalDerivative(c, f->out_real, 1, f->in, 1, r, r + 1));
    REFUSED(ctx, a->GetDirectionalDerivative(c, f->out_real, 1, &bad, 1, r, r + 1));
  } else {
    REFUSED(ctx, a->GetDirectionalDerivative(c, f->out_real, 1, f->in, 1, r, r + 1));
  }
  REFUSED(ctx, a->SetRealInputDerivatives(c, f->in, 1, &order, r));
  REFUSED(ctx, a->GetRealOutputDerivatives(c, f->out_real, 1, &order, r));
  REFUSED(ctx, a->CancelStep(c));
  OK(ctx, a->GetStatus(c, fmi2DoStepStatus, &st));
  if (st != fmi2OK) die("%s: fmi2GetStatus(fmi2DoStepStatus) gave %s", ctx->label, status_name(st));
  REFUSED(ctx, a->GetStatus(c, fmi2PendingStatus, &st));
  REFUSED(ctx, a->GetStatus(c, fmi2DoStepStatus, NULL));
  OK(ctx, a->GetRealStatus(c, fmi2LastSuccessfulTime, r));
  if (fabs(r[0] - t) > 1e-9) die("%s: last successful time %.17g, expected %.17g", ctx->label, r[0], t);
  REFUSED(ctx, a->GetRealStatus(c, fmi2DoStepStatus, r));
  REFUSED(ctx, a->GetIntegerStatus(c, fmi2DoStepStatus, &n));
  REFUSED(ctx, a->GetStringStatus(c, fmi2PendingStatus, &s));
  OK(ctx, a->GetBooleanStatus(c, fmi2Terminated, &b));
  if (b) die("%s: fmi2GetBooleanStatus(fmi2Terminated) is true while stepping", ctx->label);
}

/* ---- one instance's life ---- */

typedef struct {
  int steps, spread;
  long only_byte; /* --corrupt-byte */
  size_t state_size;
  unsigned long refusals, messages;
} Summary;

static void life(const Fmu *f, int round, Summary *sum, Trace *first) {
  const Api *a = &f->api;
  const int steps = sum->steps, half = steps / 2;
  Ctx ctx = {0};
  fmi2CallbackFunctions cb;
  snprintf(ctx.label, sizeof ctx.label, "fmu_check-%s-round%d", f->model, round);
  /* One round with every log category on, so the FMUs' event messages go through the host. */
  fmi2Component c = instantiate(f, &ctx, &cb, round == 1);
  if (round == 1) {
    OK(&ctx, a->SetDebugLogging(c, fmi2True, 0, NULL));
    OK(&ctx, a->SetDebugLogging(c, fmi2True, 1, (fmi2String[]){"logEvents"}));
  }
  initialize(f, &ctx, c, 1);

  Trace flight = {0}, again = {0};
  fly(f, &ctx, c, 0, half, &flight);
  fmi2FMUstate saved = NULL, restored = NULL;
  size_t size = 0, size2 = 0;
  OK(&ctx, a->GetFMUstate(c, &saved));
  if (!saved) die("%s: fmi2GetFMUstate handed out NULL", ctx.label);
  OK(&ctx, a->SerializedFMUstateSize(c, saved, &size));
  if (size < 9) die("%s: fmi2SerializedFMUstateSize gave %zu bytes", ctx.label, size);
  fmi2Byte *bytes = malloc(size), *bytes2 = malloc(size);
  if (!bytes || !bytes2) die("out of memory");
  REFUSED(&ctx, a->SerializeFMUstate(c, saved, bytes, size - 1));
  OK(&ctx, a->SerializeFMUstate(c, saved, bytes, size));
  fly(f, &ctx, c, half, steps, &flight);

  /* The second half again from the state in memory, from its bytes, and from its bytes
   * deserialized over an existing state; serializing the restored state gives the same bytes. */
  OK(&ctx, a->SetFMUstate(c, saved));
  fly(f, &ctx, c, half, steps, &again);
  same(f, "the flight after fmi2SetFMUstate", &flight, half, &again, steps - half);
  OK(&ctx, a->DeSerializeFMUstate(c, bytes, size, &restored));
  if (!restored) die("%s: fmi2DeSerializeFMUstate handed out NULL", ctx.label);
  OK(&ctx, a->SetFMUstate(c, restored));
  again.n = 0;
  fly(f, &ctx, c, half, steps, &again);
  same(f, "the flight after fmi2DeSerializeFMUstate", &flight, half, &again, steps - half);
  OK(&ctx, a->SerializedFMUstateSize(c, restored, &size2));
  if (size2 != size) die("%s: the deserialized state serializes to %zu bytes, not %zu", ctx.label, size2, size);
  OK(&ctx, a->SerializeFMUstate(c, restored, bytes2, size2));
  if (memcmp(bytes, bytes2, size)) die("%s: the deserialized state serializes to other bytes", ctx.label);
  fmi2FMUstate kept = restored;
  OK(&ctx, a->GetFMUstate(c, &restored)); /* overwrites the state in place */
  OK(&ctx, a->DeSerializeFMUstate(c, bytes, size, &restored));
  if (restored != kept) die("%s: fmi2Get/DeSerializeFMUstate over a state moved it", ctx.label);
  OK(&ctx, a->SetFMUstate(c, restored));
  again.n = 0;
  fly(f, &ctx, c, half, steps, &again);
  same(f, "the flight after fmi2DeSerializeFMUstate over a state", &flight, half, &again, steps - half);

  bad_states(f, &ctx, c, bytes, size, saved, sum->spread, sum->only_byte);
  bad_calls(f, &ctx, c, half);
  OK(&ctx, a->FreeFMUstate(c, &saved));
  OK(&ctx, a->FreeFMUstate(c, &restored));
  if (saved || restored) die("%s: fmi2FreeFMUstate left the pointer set", ctx.label);
  OK(&ctx, a->FreeFMUstate(c, &saved)); /* a NULL state: nothing to do */

  /* Reset, after all those errors, and the whole flight again. */
  OK(&ctx, a->Reset(c));
  initialize(f, &ctx, c, 0);
  again.n = 0;
  fly(f, &ctx, c, 0, steps, &again);
  same(f, "the flight after fmi2Reset", &flight, 0, &again, steps);
  OK(&ctx, a->Terminate(c));
  fmi2Boolean terminated = 0;
  OK(&ctx, a->GetBooleanStatus(c, fmi2Terminated, &terminated));
  if (!terminated) die("%s: fmi2GetBooleanStatus(fmi2Terminated) is false after fmi2Terminate", ctx.label);
  REFUSED(&ctx, a->DoStep(c, steps * H, H, fmi2False));
  a->FreeInstance(c);

  if (first->n) same(f, "this round's flight against the first round's", first, 0, &flight, steps);
  else *first = flight, flight.v = NULL;
  free(flight.v);
  free(again.v);
  free(bytes);
  free(bytes2);
  sum->state_size = size;
  sum->refusals += ctx.refusals;
  sum->messages += ctx.messages;
}

/* ---- side by side in threads ---- */

typedef struct {
  const Fmu *f;
  int id, steps;
  pthread_barrier_t *start;
  Trace tr;
} Job;

static void *thread_flight(void *p) {
  Job *j = p;
  const Fmu *f = j->f;
  Ctx ctx = {0};
  fmi2CallbackFunctions cb;
  snprintf(ctx.label, sizeof ctx.label, "fmu_check-%s-thread%d", f->model, j->id);
  fmi2Component c = instantiate(f, &ctx, &cb, fmi2False);
  initialize(f, &ctx, c, 0);
  /* Every instance exists and is initialized before any steps. */
  pthread_barrier_wait(j->start);
  fly(f, &ctx, c, 0, j->steps, &j->tr);
  OK(&ctx, f->api.Terminate(c));
  f->api.FreeInstance(c);
  return NULL;
}

static void threads(const Fmu *f, int n, int steps) {
  char label[96];
  Trace alone = {0};
  snprintf(label, sizeof label, "fmu_check-%s-alone", f->model);
  plain_flight(f, label, steps, &alone);
  Job *jobs = calloc(n, sizeof *jobs);
  pthread_t *tids = calloc(n, sizeof *tids);
  pthread_barrier_t start;
  if (!jobs || !tids || pthread_barrier_init(&start, NULL, n)) die("out of memory");
  for (int i = 0; i < n; i++) {
    jobs[i] = (Job){f, i, steps, &start, {0}};
    if (pthread_create(&tids[i], NULL, thread_flight, &jobs[i])) die("pthread_create failed");
  }
  for (int i = 0; i < n; i++) pthread_join(tids[i], NULL);
  for (int i = 0; i < n; i++) {
    char what[96];
    snprintf(what, sizeof what, "thread %d's flight against the one flown alone", i);
    same(f, what, &alone, 0, &jobs[i].tr, steps);
    free(jobs[i].tr.v);
  }
  pthread_barrier_destroy(&start);
  free(jobs);
  free(tids);
  free(alone.v);
}

static int int_arg(const char *opt, const char *v, int min) {
  char *end;
  long x = strtol(v ? v : "", &end, 10);
  if (!v || *end || x < min || x > 1000000) {
    fprintf(stderr, "fmu_check: %s needs a whole number >= %d\n", opt, min);
    exit(2);
  }
  return (int)x;
}

int main(int argc, char **argv) {
  int rounds = 3, n_threads = 8, thread_steps = -1;
  Summary sum = {.steps = 300, .only_byte = -1};
  const char *dir = NULL;
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i];
    if (!strcmp(o, "--rounds")) rounds = int_arg(o, argv[++i], 1);
    else if (!strcmp(o, "--steps")) sum.steps = int_arg(o, argv[++i], 4);
    else if (!strcmp(o, "--threads")) n_threads = int_arg(o, argv[++i], 0);
    else if (!strcmp(o, "--thread-steps")) thread_steps = int_arg(o, argv[++i], 1);
    else if (!strcmp(o, "--corrupt")) sum.spread = int_arg(o, argv[++i], 0);
    else if (!strcmp(o, "--corrupt-byte")) sum.only_byte = int_arg(o, argv[++i], 0);
    else if (!strcmp(o, "--verbose")) g_verbose = 1;
    else if (o[0] != '-' && !dir) dir = o;
    else {
      fprintf(stderr,
              "usage: fmu_check [--rounds R] [--steps S] [--threads T] [--thread-steps S] [--corrupt K]\n"
              "                 [--corrupt-byte P] [--verbose] UNPACKED_FMU_DIR\n");
      return 2;
    }
  }
  if (!dir) {
    fprintf(stderr, "fmu_check: no unpacked FMU folder given\n");
    return 2;
  }
  if (thread_steps < 0) thread_steps = sum.steps;
  static Fmu fmu;
  g_fmu = &fmu;
  load(&fmu, dir);
  null_instance(&fmu);
  bad_instantiations(&fmu);
  Trace first = {0};
  for (int r = 0; r < rounds; r++) life(&fmu, r, &sum, &first);
  if (n_threads) threads(&fmu, n_threads, thread_steps);
  free(first.v);
  free(fmu.ref);
  if (dlclose(fmu.lib)) die("dlclose: %s", dlerror());
  printf("fmu_check: %s: ok: %d rounds of %d steps (%zu-byte state restored 3 ways, %lu refused calls), "
         "%d threads of %d steps bit for bit\n",
         fmu.model, rounds, sum.steps, sum.state_size, sum.refusals, n_threads, thread_steps);
  return 0;
}
