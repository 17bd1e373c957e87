/*
 * Randomized call-sequence test of an FMI 2.0 Co-Simulation FMU binary (here the Animal Gaits
 * FMU): loads binaries/linux64/<modelIdentifier>.so of an unpacked FMU with dlopen and runs
 * short random call sequences through all 34 fmi2 functions, against an oracle of the FMI 2.0
 * Co-Simulation state machine.
 *
 *     fmu_fuzz UNPACKED_FMU_DIR FIRST_SEED COUNT [--keep-going] [--trace] [--no-fork]
 *              [--timeout SECONDS] [--batch N]
 *
 * Sequence k uses seed FIRST_SEED + k alone, so `fmu_fuzz DIR SEED 1 --trace` replays one.
 * Each sequence has 5-40 calls on up to 16 live instances, interleaved: calls in wrong states,
 * NULL components, arrays, strings and callbacks, unknown value references, special floats
 * (NaN, +-inf, -0, subnormals, huge), hostile strings and resource URIs, a wrong GUID, FMU
 * states (and serialized blobs, truncated and random, if the FMU can serialize).
 *
 * The oracle is conservative: it only flags what is unambiguously wrong,
 *   - fmi2OK or fmi2Warning (the call was accepted) where the standard requires a refusal: a
 *     call the Co-Simulation state table does not allow in the current state, NULL pointers
 *     with a non-zero length, unknown value references, non-finite or out-of-range values,
 *     fmi2DoStep with a non-finite time or step or h <= 0 or past stopTime, a bad stopTime;
 *   - fmi2Fatal (this FMU returns it only for a caught panic), an invalid status value;
 *   - a non-finite Real output read after an accepted fmi2DoStep;
 *   - fmi2Instantiate not returning NULL for a NULL name, a wrong GUID or fmuType;
 *   - a crash (signal) or a hang (no sequence finished within the timeout).
 * Refusals of calls the oracle considers legal, warnings and the values of the outputs are not
 * judged (other tests do that). Three call orders the strict table forbids are accepted as
 * legal: inputs set in Instantiated, any variable read in Initialization Mode, and a get after
 * a set without fmi2DoStep in between.
 *
 * Sequences run in child processes (batches of --batch, default 200), so a crash or hang is
 * caught and reported with the seed that reproduces it and the call trace up to the crash.
 * --no-fork runs everything in this process (for valgrind). Exit status: 0 no violation,
 * 1 violations (each printed with its seed and trace), 2 usage or setup error.
 *
 * Run the program with its working directory in a scratch folder: relative resource locations
 * are resolved against it. No value written could make the FMU create files (dump folders get
 * paths that cannot be created).
 */
#define _GNU_SOURCE
#include <dirent.h>
#include <dlfcn.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdatomic.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "../fmu_harness_common/fmu_harness_common.h"

/* ---- FMI 2.0 functions (the types are in fmu_harness_common.h) ------------------------------- */

/* The 34 functions, in the order of the standard's header. */
typedef enum {
    F_GetTypesPlatform, F_GetVersion, F_SetDebugLogging, F_Instantiate, F_FreeInstance,
    F_SetupExperiment, F_EnterInitializationMode, F_ExitInitializationMode, F_Terminate, F_Reset,
    F_GetReal, F_GetInteger, F_GetBoolean, F_GetString, F_SetReal, F_SetInteger, F_SetBoolean,
    F_SetString, F_GetFMUstate, F_SetFMUstate, F_FreeFMUstate, F_SerializedFMUstateSize,
    F_SerializeFMUstate, F_DeSerializeFMUstate, F_GetDirectionalDerivative,
    F_SetRealInputDerivatives, F_GetRealOutputDerivatives, F_DoStep, F_CancelStep, F_GetStatus,
    F_GetRealStatus, F_GetIntegerStatus, F_GetBooleanStatus, F_GetStringStatus, N_FUNCTIONS
} Function;

static const char *const function_names[N_FUNCTIONS] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus"};

static struct {
    const char *(*get_types_platform)(void);
    const char *(*get_version)(void);
    fmi2Status (*set_debug_logging)(fmi2Component, fmi2Boolean, size_t, const fmi2String *);
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*free_instance)(fmi2Component);
    fmi2Status (*setup_experiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                   fmi2Real);
    fmi2Status (*enter_initialization_mode)(fmi2Component);
    fmi2Status (*exit_initialization_mode)(fmi2Component);
    fmi2Status (*terminate)(fmi2Component);
    fmi2Status (*reset)(fmi2Component);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
    fmi2Status (*get_integer)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Integer *);
    fmi2Status (*get_boolean)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *);
    fmi2Status (*get_string)(fmi2Component, const fmi2ValueReference *, size_t, fmi2String *);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
    fmi2Status (*set_integer)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
    fmi2Status (*set_boolean)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *);
    fmi2Status (*set_string)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2String *);
    fmi2Status (*get_fmu_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*set_fmu_state)(fmi2Component, fmi2FMUstate);
    fmi2Status (*free_fmu_state)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*serialized_fmu_state_size)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*serialize_fmu_state)(fmi2Component, fmi2FMUstate, fmi2Byte *, size_t);
    fmi2Status (*de_serialize_fmu_state)(fmi2Component, const fmi2Byte *, size_t, fmi2FMUstate *);
    fmi2Status (*get_directional_derivative)(fmi2Component, const fmi2ValueReference *, size_t,
                                             const fmi2ValueReference *, size_t, const fmi2Real *,
                                             fmi2Real *);
    fmi2Status (*set_real_input_derivatives)(fmi2Component, const fmi2ValueReference *, size_t,
                                             const fmi2Integer *, const fmi2Real *);
    fmi2Status (*get_real_output_derivatives)(fmi2Component, const fmi2ValueReference *, size_t,
                                              const fmi2Integer *, fmi2Real *);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*cancel_step)(fmi2Component);
    fmi2Status (*get_status)(fmi2Component, fmi2StatusKind, fmi2Status *);
    fmi2Status (*get_real_status)(fmi2Component, fmi2StatusKind, fmi2Real *);
    fmi2Status (*get_integer_status)(fmi2Component, fmi2StatusKind, fmi2Integer *);
    fmi2Status (*get_boolean_status)(fmi2Component, fmi2StatusKind, fmi2Boolean *);
    fmi2Status (*get_string_status)(fmi2Component, fmi2StatusKind, fmi2String *);
} fmi;

/* ---- the model description (the few facts the oracle needs) ---------------------------------- */

typedef enum { T_REAL, T_INTEGER, T_BOOLEAN, T_STRING, N_TYPES } VarType;
typedef enum { C_PARAMETER, C_CALCULATED_PARAMETER, C_INPUT, C_OUTPUT, C_LOCAL, C_INDEPENDENT } Causality;
typedef enum { V_CONSTANT, V_FIXED, V_TUNABLE, V_DISCRETE, V_CONTINUOUS } Variability;
typedef enum { I_NONE, I_EXACT, I_APPROX, I_CALCULATED } Initial;

static const char *const type_names[N_TYPES] = {"Real", "Integer", "Boolean", "String"};
static const char *const causality_names[] = {"parameter", "calculatedParameter", "input",
                                              "output", "local", "independent"};
static const char *const variability_names[] = {"constant", "fixed", "tunable", "discrete",
                                                "continuous"};

typedef struct {
    char *name;
    unsigned vr;
    VarType type;
    Causality causality;
    Variability variability;
    Initial initial; /* the effective value: the attribute, or the standard's default */
    int has_min, has_max;
    double min, max;
    char *start; /* the start attribute as written, or NULL */
} Var;

#define MAX_CATEGORIES 32
static struct {
    char *guid;
    char *model_identifier;
    int has_model_exchange;
    int can_get_set_state, can_serialize, provides_directional_derivative, can_interpolate_inputs,
        can_run_asynchronously;
    int max_output_derivative_order;
    double step_size;
    char *categories[MAX_CATEGORIES];
    int n_categories;
    Var *vars;
    int n_vars;
    int by_type[N_TYPES][512]; /* indices into vars */
    int n_by_type[N_TYPES];
} md;

static char *read_file(const char *path, size_t *size) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    size_t got;
    while (buf && (got = fread(buf + n, 1, cap - n, f)) > 0) {
        n += got;
        if (n == cap) {
            char *bigger = realloc(buf, 2 * cap + 1);
            if (!bigger) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf) buf[n] = '\0';
    if (size) *size = n;
    return buf;
}

/* An attribute value with the five XML entities and numeric character references decoded. */
static char *xml_unescape(const char *s, size_t n) {
    char *out = malloc(4 * n + 1), *o = out;
    if (!out) exit(2);
    for (size_t i = 0; i < n;) {
        if (s[i] != '&') {
            *o++ = s[i++];
            continue;
        }
        static const struct { const char *entity; char c; } entities[] = {
            {"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}, {"&apos;", '\''}};
        int done = 0;
        for (size_t k = 0; k < sizeof entities / sizeof entities[0] && !done; k++) {
            size_t len = strlen(entities[k].entity);
            if (i + len <= n && strncmp(s + i, entities[k].entity, len) == 0) {
                *o++ = entities[k].c;
                i += len;
                done = 1;
            }
        }
        if (!done && i + 2 < n && s[i + 1] == '#') {
            char *end;
            unsigned long cp = s[i + 2] == 'x' ? strtoul(s + i + 3, &end, 16) : strtoul(s + i + 2, &end, 10);
            if (*end == ';' && cp > 0 && cp < 0x110000) {
                if (cp < 0x80) *o++ = (char)cp;
                else if (cp < 0x800) *o++ = (char)(0xC0 | cp >> 6), *o++ = (char)(0x80 | (cp & 0x3F));
                else if (cp < 0x10000)
                    *o++ = (char)(0xE0 | cp >> 12), *o++ = (char)(0x80 | ((cp >> 6) & 0x3F)),
                    *o++ = (char)(0x80 | (cp & 0x3F));
                else
                    *o++ = (char)(0xF0 | cp >> 18), *o++ = (char)(0x80 | ((cp >> 12) & 0x3F)),
                    *o++ = (char)(0x80 | ((cp >> 6) & 0x3F)), *o++ = (char)(0x80 | (cp & 0x3F));
                i = (size_t)(end - s) + 1;
                done = 1;
            }
        }
        if (!done) *o++ = s[i++];
    }
    *o = '\0';
    return out;
}

#define MAX_ATTRS 32
typedef struct {
    const char *name;
    size_t name_len;
    const char *value;
    size_t value_len;
} Attr;

typedef struct {
    const char *elem;
    size_t elem_len;
    Attr attrs[MAX_ATTRS];
    int n_attrs;
    int closing, self_closing;
} Tag;

/* Parses the tag starting at p ('<'); returns the position after its '>' (NULL at the end). */
static const char *parse_tag(const char *p, Tag *t) {
    memset(t, 0, sizeof *t);
    p++;
    if (*p == '/') t->closing = 1, p++;
    t->elem = p;
    while (*p && !strchr(" \t\r\n/>", *p)) p++;
    t->elem_len = (size_t)(p - t->elem);
    for (;;) {
        while (*p && strchr(" \t\r\n", *p)) p++;
        if (!*p) return NULL;
        if (*p == '>') return p + 1;
        if (*p == '/') {
            t->self_closing = 1;
            p++;
            continue;
        }
        const char *name = p;
        while (*p && !strchr(" \t\r\n=/>", *p)) p++;
        size_t name_len = (size_t)(p - name);
        while (*p && strchr(" \t\r\n", *p)) p++;
        if (*p != '=') continue;
        p++;
        while (*p && strchr(" \t\r\n", *p)) p++;
        if (*p != '"' && *p != '\'') continue;
        char quote = *p++;
        const char *value = p;
        while (*p && *p != quote) p++;
        if (!*p) return NULL;
        if (t->n_attrs < MAX_ATTRS)
            t->attrs[t->n_attrs++] = (Attr){name, name_len, value, (size_t)(p - value)};
        p++;
    }
}

static int elem_is(const Tag *t, const char *name) {
    return t->elem_len == strlen(name) && strncmp(t->elem, name, t->elem_len) == 0;
}

/* The decoded value of attribute `name` (malloc'd), or NULL. */
static char *attr(const Tag *t, const char *name) {
    for (int k = 0; k < t->n_attrs; k++)
        if (t->attrs[k].name_len == strlen(name) && strncmp(t->attrs[k].name, name, t->attrs[k].name_len) == 0)
            return xml_unescape(t->attrs[k].value, t->attrs[k].value_len);
    return NULL;
}

static int attr_is(const Tag *t, const char *name, const char *value) {
    char *v = attr(t, name);
    int is = v && strcmp(v, value) == 0;
    free(v);
    return is;
}

static int attr_true(const Tag *t, const char *name) {
    return attr_is(t, name, "true") || attr_is(t, name, "1");
}

static int lookup(const char *value, const char *const *names, int n, int fallback) {
    for (int k = 0; value && k < n; k++)
        if (strcmp(value, names[k]) == 0) return k;
    return fallback;
}

/* The standard's default for a missing `initial` attribute (FMI 2.0 section 2.2.7, table). */
static Initial default_initial(Causality c, Variability v) {
    if (v == V_CONSTANT) return I_EXACT;
    switch (c) {
    case C_PARAMETER: return I_EXACT;
    case C_INPUT:
    case C_INDEPENDENT: return I_NONE;
    default: return I_CALCULATED;
    }
}

static int parse_model_description(const char *path) {
    char *xml = read_file(path, NULL);
    if (!xml) return 0;
    md.step_size = 1.0 / 480.0;
    Var *current = NULL;
    int cap = 0;
    for (const char *p = strchr(xml, '<'); p; p = strchr(p, '<')) {
        if (strncmp(p, "<!--", 4) == 0) {
            const char *end = strstr(p, "-->");
            p = end ? end + 3 : NULL;
            if (!p) break;
            continue;
        }
        if (p[1] == '?' || p[1] == '!') {
            p++;
            continue;
        }
        Tag t;
        const char *next = parse_tag(p, &t);
        if (!next) break;
        p = next;
        if (t.closing) {
            if (elem_is(&t, "ScalarVariable")) current = NULL;
            continue;
        }
        if (elem_is(&t, "fmiModelDescription")) {
            md.guid = attr(&t, "guid");
        } else if (elem_is(&t, "ModelExchange")) {
            md.has_model_exchange = 1;
        } else if (elem_is(&t, "CoSimulation")) {
            md.model_identifier = attr(&t, "modelIdentifier");
            md.can_get_set_state = attr_true(&t, "canGetAndSetFMUstate");
            md.can_serialize = attr_true(&t, "canSerializeFMUstate");
            md.provides_directional_derivative = attr_true(&t, "providesDirectionalDerivative");
            md.can_interpolate_inputs = attr_true(&t, "canInterpolateInputs");
            md.can_run_asynchronously = attr_true(&t, "canRunAsynchronuously");
            char *order = attr(&t, "maxOutputDerivativeOrder");
            md.max_output_derivative_order = order ? atoi(order) : 0;
            free(order);
        } else if (elem_is(&t, "Category") && md.n_categories < MAX_CATEGORIES) {
            char *name = attr(&t, "name");
            if (name) md.categories[md.n_categories++] = name;
        } else if (elem_is(&t, "DefaultExperiment")) {
            char *h = attr(&t, "stepSize");
            if (h && strtod(h, NULL) > 0) md.step_size = strtod(h, NULL);
            free(h);
        } else if (elem_is(&t, "ScalarVariable")) {
            if (md.n_vars == cap) {
                cap = cap ? 2 * cap : 128;
                md.vars = realloc(md.vars, (size_t)cap * sizeof *md.vars);
                if (!md.vars) exit(2);
            }
            current = &md.vars[md.n_vars++];
            memset(current, 0, sizeof *current);
            current->name = attr(&t, "name");
            char *s = attr(&t, "valueReference");
            current->vr = s ? (unsigned)strtoul(s, NULL, 10) : UINT_MAX;
            free(s);
            s = attr(&t, "causality");
            current->causality = (Causality)lookup(s, causality_names, 6, C_LOCAL);
            free(s);
            s = attr(&t, "variability");
            current->variability = (Variability)lookup(s, variability_names, 5, V_CONTINUOUS);
            free(s);
            s = attr(&t, "initial");
            static const char *const initial_names[] = {"", "exact", "approx", "calculated"};
            current->initial = s ? (Initial)lookup(s, initial_names, 4, I_NONE)
                                 : default_initial(current->causality, current->variability);
            free(s);
            current->type = N_TYPES;
            if (!current->name) current->name = strdup("?");
            if (t.self_closing) current = NULL;
        } else if (current && current->type == N_TYPES) {
            VarType type = elem_is(&t, "Real")          ? T_REAL
                           : elem_is(&t, "Integer")     ? T_INTEGER
                           : elem_is(&t, "Enumeration") ? T_INTEGER
                           : elem_is(&t, "Boolean")     ? T_BOOLEAN
                           : elem_is(&t, "String")      ? T_STRING
                                                        : N_TYPES;
            if (type == N_TYPES) continue;
            current->type = type;
            char *s = attr(&t, "min");
            if (s) current->has_min = 1, current->min = strtod(s, NULL);
            free(s);
            s = attr(&t, "max");
            if (s) current->has_max = 1, current->max = strtod(s, NULL);
            free(s);
            current->start = attr(&t, "start");
        }
    }
    free(xml);
    for (int k = 0; k < md.n_vars; k++) {
        VarType type = md.vars[k].type;
        if (type < N_TYPES && md.n_by_type[type] < 512) md.by_type[type][md.n_by_type[type]++] = k;
    }
    return md.guid && md.model_identifier && md.n_vars > 0;
}

static const Var *find_var(VarType type, unsigned vr) {
    for (int k = 0; k < md.n_by_type[type]; k++)
        if (md.vars[md.by_type[type][k]].vr == vr) return &md.vars[md.by_type[type][k]];
    return NULL;
}

static const Var *var_named(const char *name) {
    for (int k = 0; k < md.n_vars; k++)
        if (strcmp(md.vars[k].name, name) == 0) return &md.vars[k];
    return NULL;
}

/* ---- facts from the resources folder ------------------------------------------------------- */

#define MAX_ROBOTS 16
static struct {
    char name[64];
    double crouch[12];
    int has_crouch;
} robots[MAX_ROBOTS];
static int n_robots;

static void read_robots(const char *resources) {
    char dir[2 * PATH_MAX];
    snprintf(dir, sizeof dir, "%s/robots", resources);
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)) && n_robots < MAX_ROBOTS) {
        size_t len = strlen(e->d_name);
        if (len < 6 || len - 5 >= sizeof robots[0].name || strcmp(e->d_name + len - 5, ".toml") != 0) continue;
        memcpy(robots[n_robots].name, e->d_name, len - 5);
        robots[n_robots].name[len - 5] = '\0';
        char path[3 * PATH_MAX];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        robots[n_robots].has_crouch = read_crouch(path, robots[n_robots].crouch);
        n_robots++;
    }
    closedir(d);
}

static int robot_index(const char *name) {
    for (int k = 0; name && k < n_robots; k++)
        if (strcmp(robots[k].name, name) == 0) return k;
    return -1;
}

static char fmu_dir[PATH_MAX], resources_dir[PATH_MAX + 16], resources_uri[4 * PATH_MAX + 64];
static const char *program;

/* ---- shared memory between the supervisor and the child that runs sequences ------------------ */

#define TRACE_SIZE (1 << 20)
#define MAX_CLASSES 256
#define EXIT_VIOLATION 10
#define EXIT_AFTER_FATAL 11

typedef struct {
    char key[240];
    long count;
    long first_seed;
} ViolationClass;

typedef struct {
    long next_seed, end_seed;   /* the child's batch */
    /* The supervisor reads these while the child writes them. The child stores the start time
     * before the seed (release) and the supervisor loads the seed before the start time
     * (acquire), so a seed it sees always comes with its own start time, never a stale one. */
    _Atomic long current_seed; /* -1 between sequences */
    volatile int current_function;
    _Atomic double sequence_started; /* CLOCK_MONOTONIC seconds */
    long sequences, violations;
    long calls[N_FUNCTIONS], accepted[N_FUNCTIONS], refused[N_FUNCTIONS];
    long instances, initializations, steps, hostile_calls;
    double initialization_seconds, step_seconds;
    int n_classes;
    ViolationClass classes[MAX_CLASSES];
    size_t trace_len;
    char trace[TRACE_SIZE];
} Shared;

static Shared *shared;
static struct {
    int keep_going, trace, fork;
    double timeout;
    long batch;
} opt = {0, 0, 1, 60.0, 200};

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Appends to the trace of the running sequence. A full buffer keeps its first TRACE_HEAD bytes
 * and starts over after them: the calls that lead to a violation or crash are at the end. */
#define TRACE_HEAD (TRACE_SIZE / 16)
static void trace_append(const char *fmt, ...) {
    char text[8192];
    va_list args;
    va_start(args, fmt);
    int n = vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    if (n <= 0) return;
    size_t len = (size_t)n < sizeof text ? (size_t)n : sizeof text - 1;
    if (shared->trace_len + len + 1 >= TRACE_SIZE) {
        static const char cut[] = "\n  [... the middle of the trace is cut ...]\n";
        shared->trace_len = TRACE_HEAD;
        memcpy(shared->trace + shared->trace_len, cut, sizeof cut - 1);
        shared->trace_len += sizeof cut - 1;
    }
    memcpy(shared->trace + shared->trace_len, text, len);
    shared->trace_len += len;
    shared->trace[shared->trace_len] = '\0';
}

static const char *signal_name(int sig) {
    switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGABRT: return "SIGABRT";
    case SIGILL: return "SIGILL";
    case SIGFPE: return "SIGFPE";
    case SIGKILL: return "SIGKILL";
    case SIGTRAP: return "SIGTRAP";
    default: return "signal";
    }
}

/* Records a violation of class `key` found in sequence `seed`; prints the trace the first time
 * a class is seen, a line for the next two, and only counts after that. */
static void record_violation(long seed, const char *key, const char *detail) {
    shared->violations++;
    ViolationClass *c = NULL;
    for (int k = 0; k < shared->n_classes; k++)
        if (strcmp(shared->classes[k].key, key) == 0) c = &shared->classes[k];
    if (!c && shared->n_classes < MAX_CLASSES) {
        c = &shared->classes[shared->n_classes++];
        snprintf(c->key, sizeof c->key, "%s", key);
        c->first_seed = seed;
    }
    long count = c ? ++c->count : 1;
    if (count == 1) {
        printf("VIOLATION seed=%ld: %s\n  %s\n  reproduce: %s %s %ld 1 --trace\n  trace:\n%s\n", seed, key, detail,
               program, fmu_dir, seed, shared->trace);
    } else if (count <= 3) {
        printf("VIOLATION seed=%ld: %s\n  %s\n", seed, key, detail);
    }
    fflush(stdout);
}

/* ---- random numbers: one xorshift64* stream per sequence ------------------------------------- */

static uint64_t rng;

static void seed_rng(uint64_t seed) {
    uint64_t z = seed + 0x9E3779B97F4A7C15ull; /* splitmix64, so that neighbouring seeds differ */
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    rng = z ? z : 1;
}

static uint64_t next_u64(void) {
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return rng * 0x2545F4914F6CDD1Dull;
}

static unsigned below(unsigned n) { return n ? (unsigned)(next_u64() % n) : 0; }
static double unit(void) { return (double)(next_u64() >> 11) * 0x1.0p-53; }
static int chance(double p) { return unit() < p; }
static double uniform(double a, double b) { return a + (b - a) * unit(); }
static double gauss(void) {
    double u = unit() + 1e-300, v = unit();
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

static double special_real(void) {
    if (chance(0.4)) { /* the non-finite ones matter most */
        static const double non_finite[] = {NAN, -NAN, INFINITY, -INFINITY};
        return non_finite[below(4)];
    }
    static const double values[] = {
        NAN, -NAN, INFINITY, -INFINITY, 0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308,
        -2.2250738585072014e-308, 1e-300, 1e300, -1e300, 1.7976931348623157e308,
        -1.7976931348623157e308, 1e16, -1e16, 1e6, -1e6, 4.9e-5};
    unsigned k = below(sizeof values / sizeof values[0] + 1);
    if (k == sizeof values / sizeof values[0]) { /* a signalling NaN */
        uint64_t bits = 0x7FF0000000000001ull;
        double x;
        memcpy(&x, &bits, sizeof x);
        return x;
    }
    return values[k];
}

/* ---- the oracle's model of one instance ------------------------------------------------------ */

typedef enum {
    S_INSTANTIATED, S_INITIALIZATION_MODE, S_STEP_COMPLETE, S_STEP_IN_PROGRESS, S_STEP_FAILED,
    S_STEP_CANCELED, S_TERMINATED, S_ERROR, S_FATAL, S_NO_INSTANCE
} State;

static const char *const state_names[] = {
    "Instantiated", "InitializationMode", "StepComplete", "StepInProgress", "StepFailed",
    "StepCanceled", "Terminated", "Error", "Fatal", "(NULL component)"};

#define B(s) (1u << (s))
#define I_ B(S_INSTANTIATED)
#define M_ B(S_INITIALIZATION_MODE)
#define C_ B(S_STEP_COMPLETE)
#define P_ B(S_STEP_IN_PROGRESS)
#define F_ B(S_STEP_FAILED)
#define X_ B(S_STEP_CANCELED)
#define T_ B(S_TERMINATED)
#define E_ B(S_ERROR)

/* The Co-Simulation column of the FMI 2.0.4 allowed-call table (section 4.2.4), written out
 * from the standard; per-variable conditions of the get/set rows are in settable(). */
static unsigned allowed_states(Function f) {
    switch (f) {
    case F_SetDebugLogging: return I_ | M_ | C_ | P_ | F_ | X_ | T_ | E_;
    case F_FreeInstance:
    case F_Reset: return I_ | M_ | C_ | F_ | X_ | T_ | E_;
    case F_SetupExperiment:
    case F_EnterInitializationMode: return I_;
    case F_ExitInitializationMode: return M_;
    case F_Terminate: return C_ | F_;
    case F_GetReal:
    case F_GetInteger:
    case F_GetBoolean:
    case F_GetString: return M_ | C_ | F_ | X_ | T_ | E_;
    case F_SetReal:
    case F_SetInteger:
    case F_SetBoolean:
    case F_SetString: return I_ | M_ | C_;
    case F_GetFMUstate:
    case F_SetFMUstate:
    case F_FreeFMUstate:
    case F_SerializedFMUstateSize:
    case F_SerializeFMUstate:
    case F_DeSerializeFMUstate: return I_ | M_ | C_ | F_ | X_ | T_ | E_;
    case F_GetDirectionalDerivative: return M_ | C_ | F_ | X_ | T_ | E_;
    case F_SetRealInputDerivatives: return I_ | M_ | C_;
    case F_GetRealOutputDerivatives: return C_ | F_ | X_ | T_ | E_;
    case F_DoStep: return C_;
    case F_CancelStep: return P_;
    case F_GetStatus:
    case F_GetRealStatus:
    case F_GetIntegerStatus:
    case F_GetBooleanStatus:
    case F_GetStringStatus: return C_ | P_ | F_ | T_;
    default: return ~0u;
    }
}

/* Whether fmi2SetXXX may set `v` in state `s`: the table's conditions (1), (3) and (6), and the
 * relaxation that inputs may be set in Instantiated. */
static int settable(const Var *v, State s) {
    if (v->variability == V_CONSTANT) return 0;
    switch (s) {
    case S_INSTANTIATED: return v->initial == I_EXACT || v->initial == I_APPROX || v->causality == C_INPUT;
    case S_INITIALIZATION_MODE: return v->initial == I_EXACT || v->causality == C_INPUT;
    case S_STEP_COMPLETE:
        return v->causality == C_INPUT || (v->causality == C_PARAMETER && v->variability == V_TUNABLE);
    default: return 0;
    }
}

typedef struct {
    State state;
    int setup_done, stop_defined;
    double start, stop;
    double time;  /* where the next fmi2DoStep starts: the last accepted tc + h */
    int stepped;  /* the outputs come from an accepted fmi2DoStep: they must be finite */
    int robot_ok; /* 1 the robot value names packed robot files, 0 it does not, -1 unknown */
    int robot;    /* index into robots[] of the robot value, -1 if not known */
    int params_set, inputs_set;
} Model;

#define MAX_INSTANCES 16
#define MAX_SAVED 6
#define MAX_BLOBS 4

typedef struct {
    fmi2FMUstate ptr;
    Model model;
    size_t serialized_size; /* 0 until fmi2SerializedFMUstateSize answered */
} Saved;

typedef struct {
    int alive, is_null;
    int id;
    fmi2Component c;
    char *name; /* the instanceName passed (a copy), NULL if NULL was passed */
    Model model;
    Saved saved[MAX_SAVED];
    int n_saved;
} Instance;

typedef struct {
    unsigned char *data;
    size_t size;
    Model model;
} Blob;

typedef struct {
    long seed;
    int n_calls;
    int stop, fatal;
    int next_id;
    Instance instances[MAX_INSTANCES];
    Instance null_instance;
    Blob blobs[MAX_BLOBS];
    int n_blobs;
    Blob *last_blob; /* the blob the last accepted fmi2SerializeFMUstate made */
} Sequence;

static Sequence *seq; /* the running sequence, for the logger */

static Model fresh_model(void) {
    Model m = {0};
    m.state = S_INSTANTIATED;
    const Var *robot = var_named("robot");
    m.robot = robot && robot->type == T_STRING ? robot_index(robot->start) : -1;
    m.robot_ok = m.robot >= 0 ? 1 : -1;
    return m;
}

/* ---- one checked call ------------------------------------------------------------------------ */

typedef struct {
    int must_refuse;
    char why[200];
    double started;
} Expect;

static void refuse(Expect *e, const char *fmt, ...) {
    if (e->must_refuse) return; /* the first reason is the class */
    e->must_refuse = 1;
    va_list args;
    va_start(args, fmt);
    vsnprintf(e->why, sizeof e->why, fmt, args);
    va_end(args);
}

/* Refuse what every fmi2Get* and fmi2Set* must refuse whatever the state: NULL arrays with a
 * non-zero length and value references the model description does not have. */
static void refuse_bad_request(Expect *e, int n, const void *vr, const void *values, int n_unknown) {
    if (n > 0 && !vr) refuse(e, "vr is NULL with nvr > 0");
    if (n > 0 && !values) refuse(e, "value is NULL with nvr > 0");
    if (vr && n_unknown) refuse(e, "an unknown value reference");
}

/* Refuse if variable `v` cannot be set in the instance's state (the state table of fmi2Set*). */
static void refuse_unsettable(Expect *e, const Instance *in, const Var *v) {
    if (v && !settable(v, in->model.state))
        refuse(e, "a %s %s variable cannot be set in state %s", variability_names[v->variability],
               causality_names[v->causality], state_names[in->model.state]);
}

static const char *status_name(fmi2Status s) {
    static const char *const names[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
    return s >= 0 && s <= 5 ? names[s] : "an invalid fmi2Status";
}

static void violation(const char *detail_fmt, const char *key_fmt, ...) {
    char key[240], detail[1024];
    va_list args;
    va_start(args, key_fmt);
    vsnprintf(key, sizeof key, key_fmt, args);
    va_end(args);
    snprintf(detail, sizeof detail, "%s", detail_fmt);
    trace_append("    !! VIOLATION: %s\n", key);
    record_violation(seq->seed, key, detail);
    seq->stop = 1;
}

/* Starts a call on `in` (the null instance for a NULL component): counts it, writes the call
 * into the trace before it is made (so that a crash shows it) and applies the state table. */
static void begin(Function f, Instance *in, Expect *e, const char *fmt, ...) {
    memset(e, 0, sizeof *e);
    shared->calls[f]++;
    shared->current_function = f;
    seq->n_calls++;
    trace_append("  [%d] ", seq->n_calls);
    if (in) {
        if (in->is_null) trace_append("NULL ");
        else trace_append("i%d(%s) ", in->id, state_names[in->model.state]);
    }
    trace_append("%s(", function_names[f]);
    va_list args;
    va_start(args, fmt);
    char text[1536];
    vsnprintf(text, sizeof text, fmt, args);
    va_end(args);
    trace_append("%s)", text);
    if (in && in->is_null) refuse(e, "the component is NULL");
    else if (in && !(allowed_states(f) & B(in->model.state)))
        refuse(e, "not allowed in state %s", state_names[in->model.state]);
    e->started = now();
}

/* Ends a call: judges the status against the expectation and applies the state changes every
 * status implies (fmi2Error: the error state; fmi2Discard of fmi2DoStep: stepFailed). Returns 1
 * if the call was accepted (fmi2OK or fmi2Warning) without a violation: then the caller applies
 * the call's own transition. */
static int end(Function f, Instance *in, const Expect *e, fmi2Status status) {
    shared->current_function = -1;
    double took = now() - e->started;
    trace_append(" -> %s%s%s%s", status_name(status), e->must_refuse ? "   [must be refused: " : "",
                 e->must_refuse ? e->why : "", e->must_refuse ? "]" : "");
    trace_append(took > 0.01 ? " (%.3f s)\n" : "\n", took);
    int accepted = status == fmi2OK || status == fmi2Warning;
    if (accepted) shared->accepted[f]++;
    else shared->refused[f]++;
    char detail[400];
    if (status < fmi2OK || status > fmi2Pending) {
        snprintf(detail, sizeof detail, "%s returned %d", function_names[f], status);
        violation(detail, "%s returned an invalid fmi2Status value", function_names[f]);
        return 0;
    }
    if (status == fmi2Fatal) {
        snprintf(detail, sizeof detail, "%s returned fmi2Fatal; this FMU returns it only for a caught panic, "
                 "and no input may cause one", function_names[f]);
        violation(detail, "%s returned fmi2Fatal", function_names[f]);
        seq->fatal = 1;
        return 0;
    }
    if (status == fmi2Pending && !md.can_run_asynchronously) {
        violation("fmi2Pending though canRunAsynchronuously is false", "%s returned fmi2Pending", function_names[f]);
        return 0;
    }
    if (e->must_refuse && accepted) {
        snprintf(detail, sizeof detail, "%s returned %s where the call must be refused (%s)", function_names[f],
                 status_name(status), e->why);
        violation(detail, "%s accepted (%s) a call that must be refused: %s", function_names[f],
                  status == fmi2OK ? "fmi2OK" : "fmi2Warning", e->why);
        return 0;
    }
    if (!in || in->is_null) return accepted;
    if (status == fmi2Error) {
        in->model.state = S_ERROR;
        in->model.stepped = 0;
    } else if (status == fmi2Discard && f == F_DoStep) {
        in->model.state = S_STEP_FAILED;
        in->model.stepped = 0;
    }
    return accepted;
}

/* ---- formatting arguments for the trace ------------------------------------------------------ */

/* A string as a quoted C literal, cut after `shown` bytes (then with its length). */
static void fmt_text(char *out, size_t size, const char *s, size_t shown) {
    if (!s) {
        snprintf(out, size, "NULL");
        return;
    }
    size_t len = strlen(s), k = 0;
    k += (size_t)snprintf(out + k, size - k, "\"");
    for (size_t i = 0; i < len && i < shown && k + 8 < size; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c >= 32 && c < 127 && c != '"' && c != '\\') out[k++] = (char)c;
        else k += (size_t)snprintf(out + k, size - k, "\\x%02x", c);
    }
    if (k + 24 < size) k += (size_t)snprintf(out + k, size - k, len > shown ? "\"...(%zu bytes)" : "\"", len);
    out[k < size ? k : size - 1] = '\0';
}

static void fmt_string(char *out, size_t size, const char *s) { fmt_text(out, size, s, 48); }

static void fmt_vrs(char *out, size_t size, const fmi2ValueReference *vr, size_t n) {
    size_t k = (size_t)snprintf(out, size, vr ? "{" : "NULL");
    for (size_t i = 0; vr && i < n && i < 16 && k + 16 < size; i++)
        k += (size_t)snprintf(out + k, size - k, i ? ",%u" : "%u", vr[i]);
    if (vr && k + 8 < size) snprintf(out + k, size - k, n > 16 ? ",...}" : "}");
}

static void fmt_reals(char *out, size_t size, const double *x, size_t n) {
    size_t k = (size_t)snprintf(out, size, x ? "{" : "NULL");
    for (size_t i = 0; x && i < n && i < 16 && k + 32 < size; i++)
        k += (size_t)snprintf(out + k, size - k, i ? ",%.17g" : "%.17g", x[i]);
    if (x && k + 8 < size) snprintf(out + k, size - k, n > 16 ? ",...}" : "}");
}

static void fmt_ints(char *out, size_t size, const int *x, size_t n) {
    size_t k = (size_t)snprintf(out, size, x ? "{" : "NULL");
    for (size_t i = 0; x && i < n && i < 16 && k + 16 < size; i++)
        k += (size_t)snprintf(out + k, size - k, i ? ",%d" : "%d", x[i]);
    if (x && k + 8 < size) snprintf(out + k, size - k, n > 16 ? ",...}" : "}");
}

/* ---- callbacks ------------------------------------------------------------------------------- */

static void logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char text[4096];
    if (!message) {
        snprintf(text, sizeof text, "(NULL message)");
    } else {
        va_list args;
        va_start(args, message);
        vsnprintf(text, sizeof text, message, args); /* every message is formatted: a bad format crashes here */
        va_end(args);
    }
    char shown[1200];
    fmt_text(shown, sizeof shown, text, 300);
    trace_append("\n      log %s [%s]: %s", status_name(status), category ? category : "NULL", shown);
    if (!seq) return;
    Instance *in = env;
    if (!message || !category) {
        violation("the logger got a NULL category or message", "logger called with a NULL category or message");
        return;
    }
    if (in && in->name && (!instance_name || strcmp(instance_name, in->name) != 0)) {
        char detail[600], a[200], b[200];
        fmt_string(a, sizeof a, instance_name);
        fmt_string(b, sizeof b, in->name);
        snprintf(detail, sizeof detail, "logger instanceName %s, the instance is %s", a, b);
        violation(detail, "logger called with an instanceName that is not the instance's");
    }
}

static void step_finished(fmi2ComponentEnvironment env, fmi2Status status) {
    (void)env;
    trace_append("\n      stepFinished(%s)", status_name(status));
}

static void *allocate_memory(size_t n, size_t size) { return calloc(n, size); }
static void free_memory(void *p) { free(p); }

/* ---- hostile values -------------------------------------------------------------------------- */

static char long_string[70000], long_path[5000];

static const char *hostile_string(void) {
    static const char *const values[] = {
        "", " ", "\t\n", "../../../../etc/passwd", "../", "..", ".", "/", "a/b", "a\\b", "C:\\x",
        "%s%s%s%n%n", "%d%x%p", "\xff\xfe\xfd", "\xc3\x28", "\xc0\xaf", "\xed\xa0\x80", "a1\n",
        " a1", "A1", "a1.toml", "robots/a1", "a1\x01", "\x7f", "nul", "CON", "~", "$HOME",
        "\xe2\x80\xae" "1a", "motion_matching ", "STAND", NULL /* long */, NULL /* long path */};
    unsigned k = below(sizeof values / sizeof values[0]);
    if (k == sizeof values / sizeof values[0] - 2) return long_string;
    if (k == sizeof values / sizeof values[0] - 1) return long_path;
    return values[k];
}

/* Values for a String variable: its start value or a known choice, else something hostile.
 * Folder and file parameters only get paths that cannot be created or that the FMU may read:
 * the fuzzer must never make the FMU write files. */
static const char *string_value(const Var *v, int hostile) {
    int writes = v->name && strstr(v->name, "dump");
    int path = v->name && (strstr(v->name, "dir") || strstr(v->name, "manifest") || strstr(v->name, "file") ||
                           strstr(v->name, "path"));
    static char buf[4][2 * PATH_MAX + 128];
    static int next;
    char *b = buf[next++ % 4];
    if (!hostile || chance(0.3)) {
        if (strcmp(v->name, "robot") == 0 && n_robots > 0 && chance(0.8)) return robots[below((unsigned)n_robots)].name;
        if (strcmp(v->name, "gait") == 0 && chance(0.8)) /* motion_matching is the slow one */
            return chance(0.05) ? "motion_matching" : chance(0.5) ? "stand" : "trot";
        return v->start ? v->start : "";
    }
    if (writes) {
        static const char *const unwritable[] = {"/dev/null/fmu_fuzz", "/dev/null/\xff\xfe", "/dev/null/../x/y",
                                                 "/proc/self/cmdline"};
        if (chance(0.2)) return long_path;
        return unwritable[below(4)];
    }
    if (path) {
        switch (below(9)) {
        case 0: return "/dev/null/fmu_fuzz/nonexistent";
        case 1: return "/dev/null/x";
        case 2: return "/proc/self/cmdline";
        case 3: snprintf(b, sizeof buf[0], "%s/robots", resources_dir); return b;
        case 4: snprintf(b, sizeof buf[0], "%s/robots/%s.toml", resources_dir, n_robots ? robots[0].name : "x"); return b;
        case 5: return "\xff\xfe/../x";
        case 6: return long_path;
        case 7: return "%s%n";
        default: return "";
        }
    }
    return hostile_string();
}

/* ---- the operations -------------------------------------------------------------------------- */

static Instance *new_slot(Sequence *q) {
    for (int k = 0; k < MAX_INSTANCES; k++)
        if (!q->instances[k].alive) return &q->instances[k];
    return NULL;
}

static void drop_instance(Instance *in) {
    free(in->name);
    memset(in, 0, sizeof *in);
}

static void op_instantiate(Sequence *q, int hostile) {
    Instance *in = new_slot(q);
    if (!in) return;
    memset(in, 0, sizeof *in);
    in->id = q->next_id++;
    char name[64], guid_buf[512], uri_buf[4 * PATH_MAX + 128];
    snprintf(name, sizeof name, "fz%ld_%d", q->seed, in->id);
    const char *instance_name = name, *guid = md.guid, *uri = resources_uri;
    fmi2Type type = fmi2CoSimulation;
    if (hostile) {
        if (chance(0.25)) instance_name = chance(0.3) ? NULL : hostile_string();
        if (chance(0.15)) type = chance(0.6) ? fmi2ModelExchange : (chance(0.5) ? 2 : -1);
        if (chance(0.2)) {
            switch (below(6)) {
            case 0: guid = NULL; break;
            case 1: guid = ""; break;
            case 2: guid = "{wrong}"; break;
            case 3: snprintf(guid_buf, sizeof guid_buf, "%sx", md.guid); guid = guid_buf; break;
            case 4: snprintf(guid_buf, sizeof guid_buf, "%.*s", (int)(strlen(md.guid) / 2), md.guid); guid = guid_buf; break;
            default:
                snprintf(guid_buf, sizeof guid_buf, "%s", md.guid);
                guid_buf[1] = guid_buf[1] == '0' ? '1' : '0';
                guid = guid_buf;
            }
        }
    }
    /* Resource locations: the good one and its other legal spellings, or something hostile. */
    if (hostile && chance(0.4)) {
        switch (below(20)) {
        case 0: uri = NULL; break;
        case 1: uri = "resources"; break;
        case 2: uri = "../resources"; break;
        case 3: uri = "http://example.com/resources"; break;
        case 4: uri = "https://example.com/fmu/resources"; break;
        case 5: uri = "file:///nonexistent/fmu_fuzz/resources"; break;
        case 6: snprintf(uri_buf, sizeof uri_buf, "file://otherhost%s", resources_dir); uri = uri_buf; break;
        case 7: snprintf(uri_buf, sizeof uri_buf, "file://%s/%%zz", resources_dir); uri = uri_buf; break;
        case 8: snprintf(uri_buf, sizeof uri_buf, "file://%s%%", resources_dir); uri = uri_buf; break;
        case 9: snprintf(uri_buf, sizeof uri_buf, "file://%s%%00/x", resources_dir); uri = uri_buf; break;
        case 10: snprintf(uri_buf, sizeof uri_buf, "file://%s/%%FF%%FE", resources_dir); uri = uri_buf; break;
        case 11: uri = ""; break;
        case 12: snprintf(uri_buf, sizeof uri_buf, "file://%s", long_path); uri = uri_buf; break;
        case 13: snprintf(uri_buf, sizeof uri_buf, "file://%s/robots", resources_dir); uri = uri_buf; break;
        case 14: uri = "file:///etc"; break;
        case 15: uri = "file:relative/resources"; break;
        case 16: uri = "file:"; break;
        case 17: uri = "\xff\xfe:/x"; break;
        case 18: uri = "file:///dev/null"; break;
        default: uri = hostile_string();
        }
    } else if (chance(0.3)) {
        switch (below(6)) { /* legal spellings of the same folder */
        case 0: snprintf(uri_buf, sizeof uri_buf, "file:%s", resources_dir); break;
        case 1: snprintf(uri_buf, sizeof uri_buf, "file://localhost%s", resources_dir); break;
        case 2: file_uri(resources_dir, uri_buf, sizeof uri_buf, 1); break;
        case 3: snprintf(uri_buf, sizeof uri_buf, "%s/", resources_uri); break;
        case 4: snprintf(uri_buf, sizeof uri_buf, "%s/../resources", resources_uri); break;
        default: snprintf(uri_buf, sizeof uri_buf, "FILE://%s", resources_dir);
        }
        uri = uri_buf;
    }
    fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, in};
    const fmi2CallbackFunctions *functions = &callbacks;
    if (chance(0.3)) callbacks.allocateMemory = allocate_memory, callbacks.freeMemory = free_memory;
    if (chance(0.2)) callbacks.stepFinished = step_finished;
    if (hostile && chance(0.2)) {
        switch (below(3)) {
        case 0: functions = NULL; break;
        case 1: callbacks.logger = NULL; break;
        default: callbacks.componentEnvironment = NULL;
        }
    }
    fmi2Boolean visible = hostile && chance(0.3) ? (fmi2Boolean)next_u64() : (fmi2Boolean)below(2);
    fmi2Boolean logging_on = hostile && chance(0.3) ? (fmi2Boolean)next_u64() : (fmi2Boolean)chance(0.2);
    in->name = instance_name ? strdup(instance_name) : NULL;
    char a[160], b[160], c[160];
    fmt_string(a, sizeof a, instance_name);
    fmt_string(b, sizeof b, guid);
    fmt_string(c, sizeof c, uri);
    Expect e;
    begin(F_Instantiate, NULL, &e, "%s, %d, %s, %s, %s, %d, %d", a, type, b, c,
          !functions ? "NULL" : !callbacks.logger ? "{logger NULL}" : !callbacks.componentEnvironment ? "{env NULL}" : "{...}",
          visible, logging_on);
    if (!instance_name) refuse(&e, "instanceName is NULL");
    if (type != fmi2CoSimulation && !(type == fmi2ModelExchange && md.has_model_exchange))
        refuse(&e, "an fmuType the model description does not declare");
    if (!guid || strcmp(guid, md.guid) != 0) refuse(&e, "a wrong GUID");
    fmi2Component comp = fmi.instantiate(instance_name, type, guid, uri, functions, visible, logging_on);
    memset(&callbacks, 0xA5, sizeof callbacks); /* only valid during the call (FMI 2.0.5) */
    shared->current_function = -1;
    trace_append(" -> %s\n", comp ? "an instance" : "NULL");
    if (comp) shared->accepted[F_Instantiate]++;
    else shared->refused[F_Instantiate]++;
    if (comp && e.must_refuse) {
        char detail[300];
        snprintf(detail, sizeof detail, "fmi2Instantiate returned an instance (%s)", e.why);
        violation(detail, "fmi2Instantiate returned an instance where it must return NULL: %s", e.why);
        fmi.free_instance(comp);
        drop_instance(in);
        return;
    }
    if (!comp) {
        drop_instance(in);
        return;
    }
    in->alive = 1;
    in->c = comp;
    in->model = fresh_model();
    shared->instances++;
}

static void forget_states(Instance *in) { in->n_saved = 0; }

static void op_free_instance(Sequence *q, Instance *in) {
    (void)q;
    Expect e;
    begin(F_FreeInstance, in, &e, "");
    fmi.free_instance(in->c);
    shared->current_function = -1;
    trace_append(" -> (void)\n");
    if (in->is_null) return;
    forget_states(in);
    drop_instance(in);
}

static void op_setup_experiment(Sequence *q, Instance *in, int hostile) {
    (void)q;
    fmi2Boolean tolerance_defined = (fmi2Boolean)chance(0.5), stop_defined = (fmi2Boolean)chance(0.6);
    double tolerance = chance(0.5) ? 1e-4 : 0.0, start = chance(0.7) ? 0.0 : uniform(-10.0, 100.0);
    double stop = start + uniform(1.0, 100.0);
    if (hostile) {
        if (chance(0.4)) start = special_real();
        if (chance(0.5)) stop = chance(0.3) ? start - uniform(1e-9, 1.0) : special_real();
        if (chance(0.4)) tolerance = chance(0.2) ? -1e-3 : special_real();
    }
    Expect e;
    begin(F_SetupExperiment, in, &e, "%d, %.17g, %.17g, %d, %.17g", tolerance_defined, tolerance, start,
          stop_defined, stop);
    if (!isfinite(start)) refuse(&e, "startTime is not finite");
    if (stop_defined && isnan(stop)) refuse(&e, "stopTime is NaN");
    if (stop_defined && isinf(stop)) refuse(&e, "stopTime is infinite");
    if (stop_defined && isfinite(start) && isfinite(stop) && stop < start) refuse(&e, "stopTime is before startTime");
    if (tolerance_defined && !isfinite(tolerance)) refuse(&e, "tolerance is not finite");
    if (tolerance_defined && tolerance < 0) refuse(&e, "tolerance is negative");
    fmi2Status s = fmi.setup_experiment(in->c, tolerance_defined, tolerance, start, stop_defined, stop);
    if (end(F_SetupExperiment, in, &e, s)) {
        in->model.setup_done = 1;
        in->model.start = start;
        in->model.stop_defined = stop_defined;
        in->model.stop = stop;
    }
}

static void op_component_call(Sequence *q, Instance *in, Function f) {
    (void)q;
    Expect e;
    begin(f, in, &e, "");
    if (f == F_ExitInitializationMode && !in->is_null && in->model.robot_ok == 0)
        refuse(&e, "the robot parameter names no packed robot");
    fmi2Status s;
    double t0 = now();
    switch (f) {
    case F_EnterInitializationMode: s = fmi.enter_initialization_mode(in->c); break;
    case F_ExitInitializationMode: s = fmi.exit_initialization_mode(in->c); break;
    case F_Terminate: s = fmi.terminate(in->c); break;
    case F_Reset: s = fmi.reset(in->c); break;
    default: s = fmi.cancel_step(in->c); refuse(&e, "no asynchronous step is in progress");
    }
    if (f == F_ExitInitializationMode) shared->initialization_seconds += now() - t0;
    if (!end(f, in, &e, s)) return;
    Model *m = &in->model;
    switch (f) {
    case F_EnterInitializationMode: m->state = S_INITIALIZATION_MODE; break;
    case F_ExitInitializationMode:
        m->state = S_STEP_COMPLETE;
        m->time = m->setup_done ? m->start : 0.0;
        m->stepped = 0;
        shared->initializations++;
        break;
    case F_Terminate: m->state = S_TERMINATED; break;
    case F_Reset: *m = fresh_model(); break;
    default: break;
    }
}

/* Picks `n` value references of `type`: known ones, with `unknown` of them unknown. */
static int pick_vrs(VarType type, fmi2ValueReference *vr, int n, int hostile, int *n_unknown) {
    *n_unknown = 0;
    for (int k = 0; k < n; k++) {
        if (md.n_by_type[type] == 0 || (hostile && chance(0.08))) {
            unsigned candidates[] = {0xFFFFFFFFu, 0x7FFFFFFFu, 0x80000000u, 1000000u, (unsigned)md.n_vars,
                                     (unsigned)md.n_vars + 1u, (unsigned)below(200)};
            unsigned v = candidates[below(sizeof candidates / sizeof candidates[0])];
            vr[k] = v;
            if (!find_var(type, v)) (*n_unknown)++;
        } else {
            vr[k] = md.vars[md.by_type[type][below((unsigned)md.n_by_type[type])]].vr;
        }
    }
    return n;
}

/* The outputs after an accepted fmi2DoStep: every Real output finite, every output readable. */
/* fmi2Get<Type> or fmi2Set<Type> (f) on n value references; `values` is that type's array (or
 * NULL, which the FMU must refuse). */
static fmi2Status get_or_set(Function f, fmi2Component c, const fmi2ValueReference *vr, int n, void *values) {
    size_t len = (size_t)n;
    switch (f) {
    case F_GetReal: return fmi.get_real(c, vr, len, values);
    case F_GetInteger: return fmi.get_integer(c, vr, len, values);
    case F_GetBoolean: return fmi.get_boolean(c, vr, len, values);
    case F_GetString: return fmi.get_string(c, vr, len, values);
    case F_SetReal: return fmi.set_real(c, vr, len, values);
    case F_SetInteger: return fmi.set_integer(c, vr, len, values);
    case F_SetBoolean: return fmi.set_boolean(c, vr, len, values);
    case F_SetString: return fmi.set_string(c, vr, len, values);
    default: abort(); /* only the eight accessors come here */
    }
}

/* How many value references one get or set call asks for (1..most; hostile: sometimes 0) and
 * which (pick_vrs); returns the count. */
static int pick_request(VarType type, int most, fmi2ValueReference *vr, int hostile, int *n_unknown) {
    int n = (int)below(hostile && chance(0.1) ? 1 : (unsigned)most) + (hostile && chance(0.1) ? 0 : 1);
    pick_vrs(type, vr, n, hostile, n_unknown);
    return n;
}

static void check_outputs(Instance *in) {
    for (VarType type = T_REAL; type <= T_INTEGER && !seq->stop; type++) {
        fmi2ValueReference vr[512];
        const Var *vars[512];
        int n = 0;
        for (int k = 0; k < md.n_by_type[type]; k++) {
            const Var *v = &md.vars[md.by_type[type][k]];
            if (v->causality == C_OUTPUT) vars[n] = v, vr[n++] = v->vr;
        }
        if (n == 0) continue;
        Function f = type == T_REAL ? F_GetReal : F_GetInteger;
        double reals[512];
        int ints[512];
        Expect e;
        begin(f, in, &e, "all %d %s outputs", n, type_names[type]);
        fmi2Status s = type == T_REAL ? fmi.get_real(in->c, vr, (size_t)n, reals)
                                      : fmi.get_integer(in->c, vr, (size_t)n, ints);
        int accepted = end(f, in, &e, s);
        if (seq->stop) return;
        char detail[1024];
        if (!accepted) {
            snprintf(detail, sizeof detail, "%s of the outputs right after an accepted fmi2DoStep returned %s",
                     function_names[f], status_name(s));
            violation(detail, "%s of the outputs refused right after an accepted fmi2DoStep", function_names[f]);
            return;
        }
        if (type != T_REAL) continue;
        size_t k = (size_t)snprintf(detail, sizeof detail, "non-finite outputs:");
        int bad = 0;
        for (int i = 0; i < n; i++)
            if (!isfinite(reals[i])) {
                bad++;
                if (k + 64 < sizeof detail) k += (size_t)snprintf(detail + k, sizeof detail - k, " %s = %g", vars[i]->name, reals[i]);
            }
        if (bad) {
            trace_append("    %s\n", detail);
            violation(detail, "a non-finite Real output after an accepted fmi2DoStep");
        }
    }
}

static void op_get(Sequence *q, Instance *in, VarType type, int hostile) {
    (void)q;
    fmi2ValueReference vr_buf[64];
    int n_unknown, n = pick_request(type, 24, vr_buf, hostile, &n_unknown);
    const fmi2ValueReference *vr = vr_buf;
    int null_values = 0;
    if (hostile && chance(0.15)) {
        if (chance(0.5)) vr = NULL;
        else null_values = 1;
    }
    size_t elem = type == T_REAL ? sizeof(double) : type == T_STRING ? sizeof(char *) : sizeof(int);
    void *values = null_values ? NULL : calloc((size_t)(n ? n : 1), elem);
    char a[200];
    fmt_vrs(a, sizeof a, vr, (size_t)n);
    Function f = (Function)(F_GetReal + type);
    Expect e;
    begin(f, in, &e, "%s, %d, %s", a, n, values ? "buffer" : "NULL");
    refuse_bad_request(&e, n, vr, values, n_unknown);
    int accepted = end(f, in, &e, get_or_set(f, in->c, vr, n, values));
    if (accepted && values && vr) {
        if (type == T_REAL) {
            char text[600];
            fmt_reals(text, sizeof text, values, (size_t)n);
            trace_append("    values %s\n", text);
            Model *m = &in->model;
            if (m->stepped && (m->state == S_STEP_COMPLETE || m->state == S_TERMINATED))
                for (int k = 0; k < n && !seq->stop; k++) {
                    const Var *v = find_var(T_REAL, vr[k]);
                    double x = ((double *)values)[k];
                    if (v && v->causality == C_OUTPUT && !isfinite(x)) {
                        char detail[300];
                        snprintf(detail, sizeof detail, "%s = %g read after an accepted fmi2DoStep", v->name, x);
                        violation(detail, "a non-finite Real output after an accepted fmi2DoStep");
                    }
                }
        } else if (type == T_STRING) {
            trace_append("    values {");
            for (int k = 0; k < n && !seq->stop; k++) {
                const char *str = ((const char **)values)[k];
                if (!str) {
                    trace_append("NULL}\n");
                    violation("fmi2GetString accepted and returned a NULL string", "fmi2GetString returned a NULL string");
                    break;
                }
                char text[200];
                fmt_string(text, sizeof text, str); /* reads the whole string: a bad pointer crashes here */
                if (k < 8) trace_append(k ? ",%s" : "%s", text);
            }
            if (!seq->stop) trace_append(n > 8 ? ",...}\n" : "}\n");
        }
    }
    free(values);
}

static double real_value(const Var *v, int hostile, int robot) {
    if (hostile && chance(0.35)) return special_real();
    if (v->causality == C_PARAMETER || v->causality == C_INPUT) {
        if (v->has_min && v->has_max) {
            if (hostile && chance(0.3)) { /* just outside, or exactly on, the range */
                switch (below(4)) {
                case 0: return nextafter(v->min, -INFINITY);
                case 1: return nextafter(v->max, INFINITY);
                case 2: return v->min;
                default: return v->max;
                }
            }
            return uniform(v->min, v->max);
        }
        if (v->name && strncmp(v->name, "q[", 2) == 0 && robot >= 0 && robots[robot].has_crouch) {
            int j = atoi(v->name + 2) - 1;
            if (j >= 0 && j < 12) return robots[robot].crouch[j] + (hostile ? 0.5 : 0.02) * gauss();
        }
    }
    double start = v->start ? strtod(v->start, NULL) : 0.0;
    return start + (hostile ? uniform(-10.0, 10.0) : 0.05 * gauss());
}

/* The robot whose crouch pose makes plausible joint angles: the instance's, else the first. */
static int current_robot(const Instance *in) {
    if (!in->is_null && in->model.robot >= 0) return in->model.robot;
    return n_robots ? 0 : -1;
}

static void op_set(Sequence *q, Instance *in, VarType type, int hostile) {
    (void)q;
    fmi2ValueReference vr_buf[64];
    int n_unknown, n = pick_request(type, 16, vr_buf, hostile, &n_unknown);
    if (!hostile) { /* mostly variables that can be set now */
        for (int k = 0; k < n; k++)
            for (int tries = 0; tries < 8; tries++) {
                const Var *v = find_var(type, vr_buf[k]);
                if (!v || settable(v, in->is_null ? S_STEP_COMPLETE : in->model.state)) break;
                vr_buf[k] = md.vars[md.by_type[type][below((unsigned)md.n_by_type[type])]].vr;
            }
        n_unknown = 0;
        for (int k = 0; k < n; k++) n_unknown += !find_var(type, vr_buf[k]);
    }
    const fmi2ValueReference *vr = vr_buf;
    double reals[64];
    int ints[64];
    const char *strings[64];
    const void *values = type == T_REAL ? (const void *)reals : type == T_STRING ? (const void *)strings : (const void *)ints;
    if (hostile && chance(0.12)) {
        if (chance(0.5)) vr = NULL;
        else values = NULL;
    }
    Expect e;
    char a[200], b[1600];
    fmt_vrs(a, sizeof a, vr, (size_t)n);
    int bad_value = 0, bad_range = 0, null_string = 0, not_settable = 0;
    const Var *not_settable_var = NULL;
    size_t bk = 0;
    b[0] = '\0';
    for (int k = 0; k < n; k++) {
        const Var *v = find_var(type, vr_buf[k]);
        if (v && !in->is_null && !settable(v, in->model.state)) not_settable = 1, not_settable_var = v;
        if (type == T_REAL) {
            reals[k] = v ? real_value(v, hostile, current_robot(in)) : uniform(-1.0, 1.0);
            if (v && !isfinite(reals[k])) bad_value = 1;
            if (v && v->causality != C_INPUT && isfinite(reals[k]) &&
                ((v->has_min && reals[k] < v->min) || (v->has_max && reals[k] > v->max)))
                bad_range = 1;
        } else if (type == T_STRING) {
            strings[k] = v ? string_value(v, hostile) : hostile_string();
            if (hostile && chance(0.05)) strings[k] = NULL;
            if (!strings[k]) null_string = 1;
        } else {
            static const int special[] = {0, 1, -1, 2, INT_MAX, INT_MIN, 42};
            ints[k] = special[below(7)];
            if (v && v->causality != C_INPUT && ((v->has_min && ints[k] < v->min) || (v->has_max && ints[k] > v->max)))
                bad_range = 1;
        }
    }
    if (values == reals) fmt_reals(b, sizeof b, reals, (size_t)n);
    else if (values == ints) fmt_ints(b, sizeof b, ints, (size_t)n);
    else if (values == (const void *)strings) {
        bk = (size_t)snprintf(b, sizeof b, "{");
        for (int k = 0; k < n && k < 8 && bk + 100 < sizeof b; k++) {
            char s[90];
            fmt_string(s, sizeof s, strings[k]);
            bk += (size_t)snprintf(b + bk, sizeof b - bk, k ? ",%s" : "%s", s);
        }
        snprintf(b + bk, sizeof b - bk, "}");
    } else snprintf(b, sizeof b, "NULL");
    Function f = (Function)(F_SetReal + type);
    begin(f, in, &e, "%s, %d, %s", a, n, b);
    refuse_bad_request(&e, n, vr, values, n_unknown);
    if (vr && not_settable) refuse_unsettable(&e, in, not_settable_var);
    if (vr && values && bad_value) refuse(&e, "a non-finite Real value");
    if (vr && values && bad_range) refuse(&e, "a parameter value outside its declared min/max");
    if (vr && values && null_string) refuse(&e, "a NULL string value");
    fmi2Status s = get_or_set(f, in->c, vr, n, (void *)values);
    if (!end(f, in, &e, s) || !vr || !values) return;
    Model *m = &in->model;
    for (int k = 0; k < n; k++) {
        const Var *v = find_var(type, vr_buf[k]);
        if (!v) continue;
        if (type == T_STRING && strcmp(v->name, "robot") == 0) {
            m->robot = s == fmi2OK ? robot_index(strings[k]) : -1;
            m->robot_ok = s == fmi2OK ? m->robot >= 0 : -1;
        }
        if (v->causality == C_PARAMETER) m->params_set = 1;
    }
}

/* begin() for an fmi2SetReal of n values, with the call's arguments in the trace. */
static void begin_set_real(Expect *e, Instance *in, const fmi2ValueReference *vr, const double *x, int n) {
    char a[400], b[1200];
    fmt_vrs(a, sizeof a, vr, (size_t)n);
    fmt_reals(b, sizeof b, x, (size_t)n);
    begin(F_SetReal, in, e, "%s, %d, %s", a, n, b);
}

/* The natural inputs of a standing robot: the crouch pose, an identity quaternion. */
static void op_set_operating_point(Sequence *q, Instance *in) {
    (void)q;
    fmi2ValueReference vr[32];
    double x[32];
    int n = 0, robot = current_robot(in);
    for (int j = 0; j < 12 && robot >= 0 && robots[robot].has_crouch; j++) {
        char name[16];
        snprintf(name, sizeof name, "q[%d]", j + 1);
        const Var *v = var_named(name);
        if (v && v->type == T_REAL) vr[n] = v->vr, x[n++] = robots[robot].crouch[j] + (chance(0.5) ? 0.01 * gauss() : 0.0);
    }
    for (int j = 0; j < 4; j++) {
        char name[24];
        snprintf(name, sizeof name, "base.quat[%d]", j + 1);
        const Var *v = var_named(name);
        if (v && v->type == T_REAL) vr[n] = v->vr, x[n++] = j == 0 ? 1.0 : 0.0;
    }
    if (n == 0) return;
    Expect e;
    begin_set_real(&e, in, vr, x, n);
    for (int k = 0; k < n; k++) refuse_unsettable(&e, in, find_var(T_REAL, vr[k]));
    fmi2Status s = fmi.set_real(in->c, vr, (size_t)n, x);
    if (end(F_SetReal, in, &e, s)) in->model.inputs_set = 1;
}

/* Robot and gait for an initialization that is cheap enough to do often: mostly the stand and
 * trot gaits (1-2 ms; the default motion_matching reads the motion database, 25-40 ms). */
static void op_set_parameters(Sequence *q, Instance *in) {
    (void)q;
    const Var *robot = var_named("robot"), *gait = var_named("gait");
    fmi2ValueReference vr[2];
    const char *values[2];
    int n = 0;
    int chosen = n_robots > 0 ? (int)below((unsigned)n_robots) : -1;
    if (robot && robot->type == T_STRING && chosen >= 0) vr[n] = robot->vr, values[n++] = robots[chosen].name;
    double r = unit();
    if (gait && gait->type == T_STRING && r < 0.97) vr[n] = gait->vr, values[n++] = r < 0.6 ? "stand" : "trot";
    in->model.params_set = 1;
    if (n == 0) return;
    char a[100], b[200], s0[64], s1[64];
    fmt_vrs(a, sizeof a, vr, (size_t)n);
    fmt_string(s0, sizeof s0, values[0]);
    fmt_string(s1, sizeof s1, n > 1 ? values[1] : "");
    snprintf(b, sizeof b, n > 1 ? "{%s,%s}" : "{%s}", s0, s1);
    Expect e;
    begin(F_SetString, in, &e, "%s, %d, %s", a, n, b);
    for (int k = 0; k < n; k++) refuse_unsettable(&e, in, find_var(T_STRING, vr[k]));
    fmi2Status s = fmi.set_string(in->c, vr, (size_t)n, values);
    if (end(F_SetString, in, &e, s) && robot && vr[0] == robot->vr) {
        in->model.robot = s == fmi2OK ? chosen : -1;
        in->model.robot_ok = s == fmi2OK ? 1 : -1;
    }
    if (seq->stop || !chance(0.4)) return;
    /* Every Real parameter at a legal value, often at an end of its range (short rise and start
     * delay get to walking within a burst of steps). */
    fmi2ValueReference pvr[64];
    double px[64];
    int np = 0;
    for (int k = 0; k < md.n_by_type[T_REAL] && np < 64; k++) {
        const Var *v = &md.vars[md.by_type[T_REAL][k]];
        if (v->causality != C_PARAMETER || !settable(v, in->model.state)) continue;
        double lo = v->has_min ? v->min : (v->start ? strtod(v->start, NULL) : 0.0);
        double hi = v->has_max ? v->max : lo;
        double r2 = unit();
        px[np] = r2 < 0.4 ? lo : r2 < 0.5 ? hi : uniform(lo, hi);
        pvr[np++] = v->vr;
    }
    if (np == 0) return;
    begin_set_real(&e, in, pvr, px, np);
    end(F_SetReal, in, &e, fmi.set_real(in->c, pvr, (size_t)np, px));
}

/* Some inputs set to values a plant could produce or a broken master could send: joints past
 * their limits, a tilted or unnormalised quaternion, commands out of range, special floats. */
static void op_perturb_inputs(Sequence *q, Instance *in, int hostile) {
    (void)q;
    fmi2ValueReference vr[16];
    double x[16];
    const Var *vars[16];
    int n = 0, want = 1 + (int)below(6), robot = current_robot(in);
    for (int tries = 0; tries < 64 && n < want && md.n_by_type[T_REAL] > 0; tries++) {
        const Var *v = &md.vars[md.by_type[T_REAL][below((unsigned)md.n_by_type[T_REAL])]];
        if (v->causality != C_INPUT) continue;
        vars[n] = v;
        vr[n] = v->vr;
        double r = unit();
        if (hostile && r < 0.3) x[n] = special_real();
        else if (r < 0.5) x[n] = real_value(v, 1, robot);
        else if (r < 0.7 && v->has_min && v->has_max) x[n] = chance(0.5) ? v->min - uniform(0, 2) : v->max + uniform(0, 2);
        else x[n] = real_value(v, 0, robot) + uniform(-1.0, 1.0);
        n++;
    }
    if (n == 0) return;
    Expect e;
    begin_set_real(&e, in, vr, x, n);
    for (int k = 0; k < n; k++) {
        if (!in->is_null) refuse_unsettable(&e, in, vars[k]);
        if (!isfinite(x[k])) refuse(&e, "a non-finite Real value");
    }
    end(F_SetReal, in, &e, fmi.set_real(in->c, vr, (size_t)n, x));
}

static void op_do_step(Sequence *q, Instance *in, int hostile) {
    (void)q;
    Model *m = &in->model;
    double tc = m->time, h = chance(0.7) ? md.step_size : uniform(1e-4, 0.05);
    fmi2Boolean no_set_prior = hostile && chance(0.2) ? (fmi2Boolean)next_u64() : (fmi2Boolean)below(2);
    if (hostile) {
        switch (below(6)) {
        case 0: tc = special_real(); break;
        case 1: h = special_real(); break;
        case 2: h = chance(0.5) ? 0.0 : -md.step_size; break;
        case 3: tc = m->time + (chance(0.5) ? 1.0 : -md.step_size); break;
        case 4: h = chance(0.5) ? 1e300 : (m->stop_defined ? m->stop - tc + 1.0 : 1e6); break;
        default: tc = special_real(), h = special_real();
        }
    }
    Expect e;
    begin(F_DoStep, in, &e, "%.17g, %.17g, %d", tc, h, no_set_prior);
    if (!isfinite(tc)) refuse(&e, "currentCommunicationPoint is not finite");
    if (!isfinite(h)) refuse(&e, "communicationStepSize is not finite");
    if (!(h > 0)) refuse(&e, "communicationStepSize <= 0");
    if (isfinite(tc) && isfinite(h) && !isfinite(tc + h)) refuse(&e, "tc + h is not finite");
    if (m->stop_defined && isfinite(tc + h) && tc + h > m->stop + 1e-6 * fmax(1.0, fabs(m->stop)))
        refuse(&e, "the step ends after stopTime");
    double t0 = now();
    fmi2Status s = fmi.do_step(in->c, tc, h, no_set_prior);
    shared->step_seconds += now() - t0;
    if (!end(F_DoStep, in, &e, s)) return;
    shared->steps++;
    m->time = tc + h;
    m->stepped = 1;
    check_outputs(in);
}

/* A run of 20-400 steps on the operating point, with commands and small joint noise now and
 * then: long enough to get past the stand-up into the gait's MPC and WBC. */
static void op_step_burst(Sequence *q, Instance *in) {
    int n = 20 + (int)below(381);
    trace_append("  -- a burst of %d steps\n", n);
    for (int k = 0; k < n && !seq->stop && in->model.state == S_STEP_COMPLETE; k++) {
        double r = unit();
        if (r < 0.05) op_set_operating_point(q, in);
        else if (r < 0.08) op_perturb_inputs(q, in, 0);
        if (in->model.state == S_STEP_COMPLETE && !seq->stop) op_do_step(q, in, 0);
    }
}

static Instance *other_instance(Sequence *q, Instance *in) {
    int k0 = (int)below(MAX_INSTANCES);
    for (int k = 0; k < MAX_INSTANCES; k++) {
        Instance *o = &q->instances[(k0 + k) % MAX_INSTANCES];
        if (o->alive && o != in && o->n_saved > 0) return o;
    }
    return NULL;
}

static void op_get_fmu_state(Sequence *q, Instance *in, int hostile) {
    (void)q;
    int reuse = !in->is_null && in->n_saved > 0 && chance(0.3) ? (int)below((unsigned)in->n_saved) : -1;
    if (reuse < 0 && !in->is_null && in->n_saved >= MAX_SAVED) reuse = 0;
    fmi2FMUstate state = reuse >= 0 ? in->saved[reuse].ptr : NULL;
    int null_arg = hostile && chance(0.2);
    Expect e;
    begin(F_GetFMUstate, in, &e, "%s", null_arg ? "NULL" : reuse >= 0 ? "&(a state to reuse)" : "&(NULL)");
    if (null_arg) refuse(&e, "FMUstate is NULL");
    fmi2Status s = fmi.get_fmu_state(in->c, null_arg ? NULL : &state);
    if (!end(F_GetFMUstate, in, &e, s) || in->is_null || null_arg) return;
    if (!state) {
        if (md.can_get_set_state) violation("fmi2GetFMUstate accepted and returned no state", "fmi2GetFMUstate accepted and returned a NULL state");
        return;
    }
    if (reuse < 0) reuse = in->n_saved++;
    in->saved[reuse] = (Saved){state, in->model, 0};
}

/* `chosen`: a state of `in` to restore, or NULL for a random choice (possibly hostile). */
static void op_set_fmu_state(Sequence *q, Instance *in, int hostile, Saved *chosen) {
    Saved *from = chosen;
    const char *what = "a state of this instance";
    Instance *other = other_instance(q, in);
    if (from) {
    } else if (!in->is_null && in->n_saved > 0 && !(hostile && chance(0.3))) {
        from = &in->saved[below((unsigned)in->n_saved)];
    } else if (other && chance(0.5)) {
        from = &other->saved[below((unsigned)other->n_saved)];
        what = "a state of another instance";
    } else {
        what = "NULL";
    }
    Expect e;
    begin(F_SetFMUstate, in, &e, "%s", what);
    if (!from) refuse(&e, "FMUstate is NULL");
    fmi2Status s = fmi.set_fmu_state(in->c, from ? from->ptr : NULL);
    if (end(F_SetFMUstate, in, &e, s) && from && !in->is_null) in->model = from->model;
}

static void op_free_fmu_state(Sequence *q, Instance *in, int hostile) {
    (void)q;
    int k = !in->is_null && in->n_saved > 0 && !(hostile && chance(0.4)) ? (int)below((unsigned)in->n_saved) : -1;
    fmi2FMUstate state = k >= 0 ? in->saved[k].ptr : NULL;
    int null_arg = k < 0 && chance(0.5);
    Expect e;
    begin(F_FreeFMUstate, in, &e, "%s", k >= 0 ? "&(a state of this instance)" : null_arg ? "NULL" : "&(NULL)");
    fmi2Status s = fmi.free_fmu_state(in->c, null_arg ? NULL : &state);
    /* Whatever the status, the pointer may be freed now: never use it again. */
    if (k >= 0) in->saved[k] = in->saved[--in->n_saved];
    end(F_FreeFMUstate, in, &e, s);
}

static void add_blob(Sequence *q, const unsigned char *data, size_t size, const Model *m) {
    Blob *b = q->n_blobs < MAX_BLOBS ? &q->blobs[q->n_blobs++] : &q->blobs[below(MAX_BLOBS)];
    if (b->data) free(b->data);
    b->data = malloc(size ? size : 1);
    if (!b->data) exit(2);
    memcpy(b->data, data, size);
    b->size = size;
    b->model = *m;
    q->last_blob = b;
}

/* fmi2SerializedFMUstateSize, then fmi2SerializeFMUstate into a buffer of that size (or a wrong
 * one). Without canSerializeFMUstate only the state table and NULL components are judged. */
static void op_serialize(Sequence *q, Instance *in, int hostile) {
    if (!in->is_null && in->n_saved == 0 && !hostile) op_get_fmu_state(q, in, 0);
    if (seq->stop) return;
    int k = !in->is_null && in->n_saved > 0 ? (int)below((unsigned)in->n_saved) : -1;
    fmi2FMUstate state = k >= 0 ? in->saved[k].ptr : NULL;
    int null_size = hostile && chance(0.15);
    size_t size = 0;
    Expect e;
    begin(F_SerializedFMUstateSize, in, &e, "%s, %s", state ? "a state" : "NULL", null_size ? "NULL" : "&size");
    if (md.can_serialize && !state) refuse(&e, "FMUstate is NULL");
    if (md.can_serialize && null_size) refuse(&e, "size is NULL");
    fmi2Status s = fmi.serialized_fmu_state_size(in->c, state, null_size ? NULL : &size);
    int size_known = end(F_SerializedFMUstateSize, in, &e, s) && state && !null_size;
    if (seq->stop) return;
    if (!size_known) {
        if (!hostile) return;
        size = 64; /* still call fmi2SerializeFMUstate, with something */
    } else {
        trace_append("    size %zu\n", size);
        if (md.can_serialize && size > (1u << 30)) {
            violation("fmi2SerializedFMUstateSize returned more than 1 GiB", "fmi2SerializedFMUstateSize returned an absurd size");
            return;
        }
        if (k >= 0) in->saved[k].serialized_size = size;
    }
    size_t buffer_size = size;
    int null_buffer = 0;
    if (hostile) {
        switch (below(4)) {
        case 0: buffer_size = size ? size - 1 : 0; break;
        case 1: buffer_size = size / 2; break;
        case 2: null_buffer = 1; break;
        default: buffer_size = size + 16;
        }
    }
    unsigned char *buffer = null_buffer ? NULL : malloc(buffer_size ? buffer_size : 1);
    begin(F_SerializeFMUstate, in, &e, "%s, %s, %zu", state ? "a state" : "NULL", buffer ? "buffer" : "NULL", buffer_size);
    if (md.can_serialize && !state) refuse(&e, "FMUstate is NULL");
    if (md.can_serialize && buffer_size < size) refuse(&e, "the buffer is smaller than fmi2SerializedFMUstateSize");
    if (md.can_serialize && !buffer && buffer_size > 0) refuse(&e, "serializedState is NULL with size > 0");
    s = fmi.serialize_fmu_state(in->c, state, (fmi2Byte *)buffer, buffer_size);
    if (end(F_SerializeFMUstate, in, &e, s) && buffer && k >= 0 && buffer_size >= size && md.can_serialize)
        add_blob(q, buffer, size, &in->saved[k].model);
    free(buffer);
}

/* `chosen`: the blob to deserialize, or NULL for a random one (or none). */
static void op_deserialize(Sequence *q, Instance *in, int hostile, Blob *chosen) {
    Blob *blob = chosen ? chosen : q->n_blobs > 0 ? &q->blobs[below((unsigned)q->n_blobs)] : NULL;
    size_t size = blob ? blob->size : 64;
    unsigned char *data = malloc(size ? size : 1);
    if (!data) exit(2);
    const char *what = "the blob";
    int bad = 0, null_data = 0, null_state = 0;
    if (blob) memcpy(data, blob->data, size);
    if (!blob || (hostile && chance(0.7))) {
        switch (blob ? below(5) : 1) {
        case 0: size = size ? size - 1 : 0; what = "the blob, truncated by one byte"; bad = 1; break;
        case 1:
            for (size_t i = 0; i < size; i++) data[i] = (unsigned char)next_u64();
            what = "random bytes";
            bad = size >= 16;
            break;
        case 2: size = size / 2; what = "the blob, first half"; bad = 1; break;
        case 3: null_data = chance(0.5); null_state = !null_data; what = null_data ? "NULL data" : "the blob, FMUstate NULL"; break;
        default: size = 0; what = "zero bytes"; bad = 1;
        }
    }
    fmi2FMUstate state = NULL;
    Expect e;
    begin(F_DeSerializeFMUstate, in, &e, "%s, %zu, %s", what, size, null_state ? "NULL" : "&(NULL)");
    if (md.can_serialize && bad) refuse(&e, "a truncated, empty or random blob");
    if (md.can_serialize && null_data && size > 0) refuse(&e, "serializedState is NULL with size > 0");
    if (md.can_serialize && null_state) refuse(&e, "FMUstate is NULL");
    fmi2Status s = fmi.de_serialize_fmu_state(in->c, null_data ? NULL : (const fmi2Byte *)data, size,
                                              null_state ? NULL : &state);
    free(data);
    if (!end(F_DeSerializeFMUstate, in, &e, s) || in->is_null || null_state || !md.can_serialize) return;
    if (!state) {
        violation("fmi2DeSerializeFMUstate accepted and returned no state", "fmi2DeSerializeFMUstate accepted and returned a NULL state");
        return;
    }
    if (in->n_saved < MAX_SAVED) {
        in->saved[in->n_saved++] = (Saved){state, blob && !bad ? blob->model : in->model, 0};
    } else { /* no room to keep it: give it back */
        Expect e2;
        begin(F_FreeFMUstate, in, &e2, "&(the deserialized state)");
        end(F_FreeFMUstate, in, &e2, fmi.free_fmu_state(in->c, &state));
    }
}

static Instance *random_instance(Sequence *q) {
    int alive[MAX_INSTANCES], n = 0;
    for (int k = 0; k < MAX_INSTANCES; k++)
        if (q->instances[k].alive) alive[n++] = k;
    return n ? &q->instances[alive[below((unsigned)n)]] : NULL;
}

/* A state saved, serialized, deserialized into this instance or another one, and restored there:
 * the round trip a master makes to continue a run elsewhere. */
static void op_round_trip(Sequence *q, Instance *in) {
    if (!md.can_serialize) return;
    q->last_blob = NULL;
    op_serialize(q, in, 0);
    if (seq->stop || !q->last_blob) return;
    Instance *to = in;
    if (chance(0.5)) {
        Instance *other = random_instance(q);
        if (other) to = other;
    }
    int before = to->n_saved;
    op_deserialize(q, to, 0, q->last_blob);
    if (seq->stop || to->n_saved != before + 1) return;
    op_set_fmu_state(q, to, 0, &to->saved[to->n_saved - 1]);
}

/* Real value references of one causality, a few of them, some unknown if hostile. */
static int real_vrs_of(Causality c, fmi2ValueReference *vr, int max, int hostile) {
    int n = 0, want = 1 + (int)below((unsigned)max);
    for (int tries = 0; tries < 64 && n < want && md.n_by_type[T_REAL] > 0; tries++) {
        const Var *v = &md.vars[md.by_type[T_REAL][below((unsigned)md.n_by_type[T_REAL])]];
        if (v->causality == c) vr[n++] = v->vr;
    }
    if (hostile && n > 0 && chance(0.3)) vr[below((unsigned)n)] = 0xFFFFFFFFu;
    return n;
}

static void op_directional_derivative(Sequence *q, Instance *in, int hostile) {
    (void)q;
    fmi2ValueReference unknown[8], known[8];
    double dv_known[8] = {1, 0, 0, 0, 0, 0, 0, 0}, dv_unknown[8];
    int nu = real_vrs_of(C_OUTPUT, unknown, 4, hostile), nk = real_vrs_of(C_INPUT, known, 4, hostile);
    int null_which = hostile && chance(0.3) ? 1 + (int)below(4) : 0;
    Expect e;
    begin(F_GetDirectionalDerivative, in, &e, "%d unknowns, %d knowns%s", nu, nk, null_which ? ", a NULL array" : "");
    if (md.provides_directional_derivative && null_which) refuse(&e, "a NULL array with a non-zero length");
    fmi2Status s = fmi.get_directional_derivative(in->c, null_which == 1 ? NULL : unknown, (size_t)nu,
                                                  null_which == 2 ? NULL : known, (size_t)nk,
                                                  null_which == 3 ? NULL : dv_known,
                                                  null_which == 4 ? NULL : dv_unknown);
    end(F_GetDirectionalDerivative, in, &e, s);
}

static void op_input_derivatives(Sequence *q, Instance *in, int hostile, int set) {
    (void)q;
    fmi2ValueReference vr[8];
    fmi2Integer order[8];
    double value[8];
    int n = real_vrs_of(set ? C_INPUT : C_OUTPUT, vr, 4, hostile);
    for (int k = 0; k < n; k++) order[k] = hostile && chance(0.3) ? (fmi2Integer)next_u64() : 1, value[k] = hostile ? special_real() : 0.1;
    int null_which = hostile && chance(0.3) ? 1 + (int)below(3) : 0;
    Function f = set ? F_SetRealInputDerivatives : F_GetRealOutputDerivatives;
    Expect e;
    char a[200];
    fmt_vrs(a, sizeof a, null_which == 1 ? NULL : vr, (size_t)n);
    begin(f, in, &e, "%s, %d, %s, %s", a, n, null_which == 2 ? "NULL" : "order", null_which == 3 ? "NULL" : "value");
    int capable = set ? md.can_interpolate_inputs : md.max_output_derivative_order > 0;
    if (capable && null_which && n > 0) refuse(&e, "a NULL array with nvr > 0");
    fmi2Status s = set ? fmi.set_real_input_derivatives(in->c, null_which == 1 ? NULL : vr, (size_t)n,
                                                        null_which == 2 ? NULL : order, null_which == 3 ? NULL : value)
                       : fmi.get_real_output_derivatives(in->c, null_which == 1 ? NULL : vr, (size_t)n,
                                                         null_which == 2 ? NULL : order, null_which == 3 ? NULL : value);
    end(f, in, &e, s);
}

static void op_get_status(Sequence *q, Instance *in, int hostile) {
    (void)q;
    Function f = (Function)(F_GetStatus + below(5));
    fmi2StatusKind kind = (fmi2StatusKind)below(4);
    if (hostile && chance(0.3)) {
        static const int invalid[] = {4, 5, 99, -1, INT_MAX};
        kind = invalid[below(5)];
    }
    int null_value = hostile && chance(0.2);
    union {
        fmi2Status status;
        double real;
        int integer;
        const char *string;
    } value;
    memset(&value, 0, sizeof value);
    Expect e;
    begin(f, in, &e, "%d, %s", kind, null_value ? "NULL" : "&value");
    if (kind < 0 || kind > fmi2Terminated) refuse(&e, "not an fmi2StatusKind");
    if (null_value) refuse(&e, "value is NULL");
    void *p = null_value ? NULL : &value;
    fmi2Status s;
    switch (f) {
    case F_GetStatus: s = fmi.get_status(in->c, kind, p); break;
    case F_GetRealStatus: s = fmi.get_real_status(in->c, kind, p); break;
    case F_GetIntegerStatus: s = fmi.get_integer_status(in->c, kind, p); break;
    case F_GetBooleanStatus: s = fmi.get_boolean_status(in->c, kind, p); break;
    default: s = fmi.get_string_status(in->c, kind, p);
    }
    if (end(f, in, &e, s) && f == F_GetStringStatus && !null_value && value.string) {
        char text[200];
        fmt_string(text, sizeof text, value.string);
        trace_append("    value %s\n", text);
    }
}

static void op_debug_logging(Sequence *q, Instance *in, int hostile) {
    (void)q;
    const char *categories[8];
    int n = (int)below(4);
    int null_array = 0, null_element = 0;
    for (int k = 0; k < n; k++) {
        if (md.n_categories > 0 && !(hostile && chance(0.5))) categories[k] = md.categories[below((unsigned)md.n_categories)];
        else categories[k] = chance(0.5) ? "logNoSuchCategory" : hostile_string();
    }
    if (hostile && n > 0 && chance(0.2)) {
        if (chance(0.5)) null_array = 1;
        else categories[below((unsigned)n)] = NULL, null_element = 1;
    }
    fmi2Boolean on = hostile && chance(0.2) ? (fmi2Boolean)next_u64() : (fmi2Boolean)below(2);
    char b[600];
    size_t k = (size_t)snprintf(b, sizeof b, null_array ? "NULL" : "{");
    for (int i = 0; !null_array && i < n; i++) {
        char s[120];
        fmt_string(s, sizeof s, categories[i]);
        k += (size_t)snprintf(b + k, sizeof b - k, i ? ",%s" : "%s", s);
    }
    if (!null_array) snprintf(b + k, sizeof b - k, "}");
    Expect e;
    begin(F_SetDebugLogging, in, &e, "%d, %d, %s", on, n, b);
    if (null_array) refuse(&e, "categories is NULL with nCategories > 0");
    if (null_element) refuse(&e, "a NULL category name");
    fmi2Status s = fmi.set_debug_logging(in->c, on, (size_t)n, null_array ? NULL : categories);
    end(F_SetDebugLogging, in, &e, s);
}

static void op_platform_and_version(Sequence *q) {
    (void)q;
    Expect e;
    begin(F_GetTypesPlatform, NULL, &e, "");
    const char *platform = fmi.get_types_platform();
    char text[100];
    fmt_string(text, sizeof text, platform);
    trace_append(" -> %s\n", text);
    shared->current_function = -1;
    if (!platform || strcmp(platform, "default") != 0)
        violation("fmi2GetTypesPlatform must return \"default\"", "fmi2GetTypesPlatform did not return \"default\"");
    begin(F_GetVersion, NULL, &e, "");
    const char *version = fmi.get_version();
    fmt_string(text, sizeof text, version);
    trace_append(" -> %s\n", text);
    shared->current_function = -1;
    if (!version || strcmp(version, "2.0") != 0)
        violation("fmi2GetVersion must return \"2.0\"", "fmi2GetVersion did not return \"2.0\"");
}

/* One random call on `in` (possibly the null instance), arguments hostile or not. Half of the
 * time only calls the state table allows now, so that sequences get past Instantiated. */
static void random_op(Sequence *q, Instance *in, int hostile) {
    static const Function ops[] = {
        F_SetupExperiment, F_EnterInitializationMode, F_ExitInitializationMode, F_Terminate, F_Reset,
        F_CancelStep, F_GetReal, F_GetInteger, F_GetBoolean, F_GetString, F_SetReal, F_SetReal,
        F_SetInteger, F_SetBoolean, F_SetString, F_GetFMUstate, F_SetFMUstate, F_FreeFMUstate,
        F_SerializeFMUstate, F_DeSerializeFMUstate, F_GetDirectionalDerivative,
        F_SetRealInputDerivatives, F_GetRealOutputDerivatives, F_DoStep, F_DoStep, F_GetStatus,
        F_SetDebugLogging, F_FreeInstance};
    const unsigned n_ops = sizeof ops / sizeof ops[0];
    if (hostile) shared->hostile_calls++;
    Function f = ops[below(n_ops)];
    if (!in->is_null && chance(0.5))
        for (int tries = 0; tries < 8 && !(allowed_states(f) & B(in->model.state)); tries++) f = ops[below(n_ops)];
    switch (f) {
    case F_SetupExperiment: op_setup_experiment(q, in, hostile); break;
    case F_EnterInitializationMode:
    case F_ExitInitializationMode:
    case F_Terminate:
    case F_Reset:
    case F_CancelStep: op_component_call(q, in, f); break;
    case F_GetReal:
    case F_GetInteger:
    case F_GetBoolean:
    case F_GetString: op_get(q, in, (VarType)(f - F_GetReal), hostile); break;
    case F_SetReal:
    case F_SetInteger:
    case F_SetBoolean:
    case F_SetString: op_set(q, in, (VarType)(f - F_SetReal), hostile); break;
    case F_GetFMUstate: op_get_fmu_state(q, in, hostile); break;
    case F_SetFMUstate: op_set_fmu_state(q, in, hostile, NULL); break;
    case F_FreeFMUstate: op_free_fmu_state(q, in, hostile); break;
    case F_SerializeFMUstate: op_serialize(q, in, hostile); break;
    case F_DeSerializeFMUstate: op_deserialize(q, in, hostile, NULL); break;
    case F_GetDirectionalDerivative: op_directional_derivative(q, in, hostile); break;
    case F_SetRealInputDerivatives: op_input_derivatives(q, in, hostile, 1); break;
    case F_GetRealOutputDerivatives: op_input_derivatives(q, in, hostile, 0); break;
    case F_DoStep: op_do_step(q, in, hostile); break;
    case F_GetStatus: op_get_status(q, in, hostile); break;
    case F_SetDebugLogging: op_debug_logging(q, in, hostile); break;
    default:
        if (in->is_null || chance(0.3)) op_free_instance(q, in);
        else op_get(q, in, T_REAL, hostile);
    }
}

/* The call a well-behaved master would make next, so that sequences reach every state. */
static void progress_op(Sequence *q, Instance *in) {
    Model *m = &in->model;
    double r = unit();
    switch (m->state) {
    case S_INSTANTIATED:
        if (!m->setup_done) op_setup_experiment(q, in, 0);
        else if (!m->params_set) op_set_parameters(q, in);
        else if (!m->inputs_set && r < 0.3) op_set_operating_point(q, in);
        else op_component_call(q, in, F_EnterInitializationMode);
        break;
    case S_INITIALIZATION_MODE:
        if (!m->inputs_set && r < 0.8) op_set_operating_point(q, in);
        else op_component_call(q, in, F_ExitInitializationMode);
        break;
    case S_STEP_COMPLETE:
        if (r < 0.08) op_step_burst(q, in);
        else if (r < 0.5) op_do_step(q, in, chance(0.1));
        else if (r < 0.62) op_set_operating_point(q, in);
        else if (r < 0.75) op_perturb_inputs(q, in, chance(0.3));
        else if (r < 0.85) op_get(q, in, T_REAL, 0);
        else if (r < 0.90) op_get_fmu_state(q, in, 0);
        else if (r < 0.93) op_set_fmu_state(q, in, 0, NULL);
        else if (r < 0.96) op_round_trip(q, in);
        else if (r < 0.98) op_component_call(q, in, F_Terminate);
        else op_component_call(q, in, F_Reset);
        break;
    case S_TERMINATED:
        if (r < 0.5) op_component_call(q, in, F_Reset);
        else if (r < 0.8) op_free_instance(q, in);
        else op_get(q, in, T_REAL, 0);
        break;
    case S_ERROR:
        if (r < 0.5) op_component_call(q, in, F_Reset);
        else if (r < 0.7 && in->n_saved > 0) op_set_fmu_state(q, in, 0, NULL);
        else if (r < 0.9) op_free_instance(q, in);
        else op_get(q, in, T_REAL, 0);
        break;
    case S_STEP_FAILED:
        op_component_call(q, in, r < 0.5 ? F_Terminate : F_Reset);
        break;
    default: op_free_instance(q, in);
    }
}


static void run_sequence(long seed) {
    Sequence *q = calloc(1, sizeof *q);
    if (!q) exit(2);
    seq = q;
    q->seed = seed;
    q->null_instance.is_null = 1;
    q->null_instance.model.state = S_NO_INSTANCE;
    seed_rng((uint64_t)seed);
    shared->trace_len = 0;
    shared->trace[0] = '\0';
    trace_append("seed %ld\n", seed);
    int n_start = chance(0.08) ? 4 + (int)below(13) : 1 + (chance(0.3) ? (int)below(3) : 0);
    for (int k = 0; k < n_start && !q->stop; k++) op_instantiate(q, chance(0.15));
    /* Half of the sequences mostly follow the life cycle (and so reach stepping, where NaN and
     * infinite outputs would show); the other half are mostly random calls. */
    double progress = chance(0.5) ? 0.85 : 0.45;
    int length = 5 + (int)below(36);
    for (int step = 0; step < length && !q->stop; step++) {
        Instance *in = random_instance(q);
        double r = unit();
        if (!in || r < 0.03) op_instantiate(q, chance(0.4));
        else if (r < 0.05) random_op(q, &q->null_instance, chance(0.5));
        else if (r < 0.06) op_platform_and_version(q);
        else if (r < 0.07) op_free_instance(q, in);
        else if (r < 0.07 + progress) progress_op(q, in);
        else random_op(q, in, chance(0.5));
    }
    if (!q->fatal) /* after fmi2Fatal no call is allowed, not even fmi2FreeInstance */
        for (int k = 0; k < MAX_INSTANCES; k++)
            if (q->instances[k].alive) op_free_instance(q, &q->instances[k]);
    for (int k = 0; k < q->n_blobs; k++) free(q->blobs[k].data);
    shared->sequences++;
    if (opt.trace) {
        printf("%s", shared->trace);
        fflush(stdout);
    }
    int fatal = q->fatal;
    if (!fatal) free(q);
    seq = NULL;
    if (fatal) {
        fflush(stdout);
        _exit(EXIT_AFTER_FATAL);
    }
}

/* ---- the supervisor -------------------------------------------------------------------------- */

static void run_batch(void) {
    for (long seed = shared->next_seed; seed < shared->end_seed; seed++) {
        long violations = shared->violations;
        atomic_store_explicit(&shared->sequence_started, now(), memory_order_relaxed);
        atomic_store_explicit(&shared->current_seed, seed, memory_order_release);
        run_sequence(seed);
        atomic_store_explicit(&shared->current_seed, -1, memory_order_release);
        if (shared->violations > violations && !opt.keep_going) {
            fflush(stdout);
            if (opt.fork) _exit(EXIT_VIOLATION);
            return;
        }
    }
}

typedef enum { CHILD_DONE, CHILD_STOPPED, CHILD_CRASHED, CHILD_HUNG } ChildEnd;

/* Runs seeds [first, end) in one child; returns how it ended and the signal if it crashed. */
static ChildEnd run_child(long first, long end, int *signal_out) {
    shared->next_seed = first;
    shared->end_seed = end;
    atomic_store(&shared->current_seed, -1);
    atomic_store(&shared->sequence_started, now());
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        perror("fork");
        exit(2);
    }
    if (pid == 0) {
        run_batch();
        fflush(stdout);
        _exit(0);
    }
    for (;;) {
        int status;
        pid_t done = waitpid(pid, &status, WNOHANG);
        if (done == pid) {
            if (WIFSIGNALED(status)) {
                *signal_out = WTERMSIG(status);
                return CHILD_CRASHED;
            }
            int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
            if (code == 0) return CHILD_DONE;
            if (code == EXIT_VIOLATION || code == EXIT_AFTER_FATAL) return CHILD_STOPPED;
            *signal_out = 0;
            return CHILD_CRASHED; /* exit() from inside the FMU, or a harness error */
        }
        long running = atomic_load_explicit(&shared->current_seed, memory_order_acquire);
        double started = atomic_load_explicit(&shared->sequence_started, memory_order_relaxed);
        if (running >= 0 && now() - started > opt.timeout) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            return CHILD_HUNG;
        }
        struct timespec pause = {0, 2000000};
        nanosleep(&pause, NULL);
    }
}

static void supervise(long first, long count) {
    long seed = first, end_seed = first + count;
    while (seed < end_seed) {
        long batch_end = seed + opt.batch < end_seed ? seed + opt.batch : end_seed;
        int sig = 0;
        ChildEnd how = run_child(seed, batch_end, &sig);
        if (how == CHILD_DONE) {
            seed = batch_end;
            continue;
        }
        long at = atomic_load(&shared->current_seed);
        if (how == CHILD_STOPPED) {
            if (!opt.keep_going && shared->violations > 0) return;
            seed = at >= 0 ? at + 1 : batch_end; /* after fmi2Fatal: the rest in a fresh process */
            continue;
        }
        if (at < 0) { /* died between sequences */
            fprintf(stderr, "fmu_fuzz: the child died outside a sequence (signal %d)\n", sig);
            shared->violations++;
            return;
        }
        const char *function = shared->current_function >= 0 && shared->current_function < N_FUNCTIONS
                                   ? function_names[shared->current_function]
                                   : "the harness";
        char key[240], detail[400];
        if (how == CHILD_HUNG) {
            snprintf(key, sizeof key, "hang: a sequence ran longer than %g s, in %s", opt.timeout, function);
            snprintf(detail, sizeof detail, "killed after %g s", opt.timeout);
        } else if (sig) {
            snprintf(key, sizeof key, "crash: %s in %s", signal_name(sig), function);
            snprintf(detail, sizeof detail, "the child process died of signal %d (%s)", sig, strsignal(sig));
        } else {
            snprintf(key, sizeof key, "crash: the process exited in %s", function);
            snprintf(detail, sizeof detail, "the child process exited with an unexpected status");
        }
        /* The trace is the crashed child's, up to the call that crashed. */
        record_violation(at, key, detail);
        if (how == CHILD_CRASHED) { /* does the seed crash on its own, in a fresh process? */
            int sig2 = 0;
            ChildEnd again = run_child(at, at + 1, &sig2);
            printf("  seed %ld alone in a fresh process: %s\n", at,
                   again == CHILD_CRASHED ? "crashes again" : "does not crash (depends on earlier sequences)");
        }
        if (!opt.keep_going) return;
        seed = at + 1;
    }
}

/* ---- main ------------------------------------------------------------------------------------ */

/* The struct `fmi` holds one function pointer per function, in the order of function_names. */
static void load(void *lib) {
    _Static_assert(sizeof fmi == N_FUNCTIONS * sizeof(void (*)(void)), "one pointer per function");
    for (int f = 0; f < N_FUNCTIONS; f++) {
        void *p = symbol(lib, function_names[f]);
        memcpy((char *)&fmi + (size_t)f * sizeof(void (*)(void)), &p, sizeof p);
    }
}

int main(int argc, char **argv) {
    program = argv[0];
    const char *positional[3];
    int n_positional = 0;
    for (int k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--keep-going") == 0) opt.keep_going = 1;
        else if (strcmp(argv[k], "--trace") == 0) opt.trace = 1;
        else if (strcmp(argv[k], "--no-fork") == 0) opt.fork = 0;
        else if (strcmp(argv[k], "--timeout") == 0 && k + 1 < argc) opt.timeout = atof(argv[++k]);
        else if (strcmp(argv[k], "--batch") == 0 && k + 1 < argc) opt.batch = atol(argv[++k]);
        else if (argv[k][0] != '-' && n_positional < 3) positional[n_positional++] = argv[k];
        else n_positional = -100;
    }
    if (n_positional != 3 || opt.batch < 1 || opt.timeout <= 0) {
        fprintf(stderr, "usage: %s UNPACKED_FMU_DIR FIRST_SEED COUNT [--keep-going] [--trace] [--no-fork] "
                        "[--timeout SECONDS] [--batch N]\n", argv[0]);
        return 2;
    }
    long first = atol(positional[1]), count = atol(positional[2]);
    if (!realpath(positional[0], fmu_dir)) {
        perror(positional[0]);
        return 2;
    }
    char path[2 * PATH_MAX];
    snprintf(path, sizeof path, "%s/modelDescription.xml", fmu_dir);
    if (!parse_model_description(path)) {
        fprintf(stderr, "%s: no guid, modelIdentifier or variables (run `make fmu`)\n", path);
        return 2;
    }
    snprintf(resources_dir, sizeof resources_dir, "%s/resources", fmu_dir);
    file_uri(resources_dir, resources_uri, sizeof resources_uri, 0);
    read_robots(resources_dir);
    memset(long_string, 'x', sizeof long_string - 1);
    /* Under /dev/null, so that no prefix of it can be created as a folder. */
    for (size_t k = 0; k + 1 < sizeof long_path; k++) long_path[k] = k % 200 == 0 ? '/' : 'p';
    memcpy(long_path, "/dev/null/", 10);
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", fmu_dir, md.model_identifier);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    load(lib);
    shared = opt.fork ? mmap(NULL, sizeof *shared, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0)
                      : calloc(1, sizeof *shared);
    if (!shared || shared == MAP_FAILED) {
        perror("shared memory");
        return 2;
    }
    shared->current_function = -1;
    double t0 = now();
    if (opt.fork) {
        supervise(first, count);
    } else {
        shared->next_seed = first;
        shared->end_seed = first + count;
        run_batch();
    }
    double wall = now() - t0;
    long calls = 0;
    for (int f = 0; f < N_FUNCTIONS; f++) calls += shared->calls[f];
    printf("fmu_fuzz: %ld sequences (seeds %ld..%ld), %ld calls (%ld with hostile arguments), %ld instances, "
           "%ld initializations (%.3f s), %ld accepted steps (%.3f s), wall %.2f s (%.2f ms per sequence)\n",
           shared->sequences, first, first + count - 1, calls, shared->hostile_calls, shared->instances,
           shared->initializations, shared->initialization_seconds, shared->steps, shared->step_seconds, wall,
           shared->sequences ? 1e3 * wall / (double)shared->sequences : 0.0);
    printf("fmu_fuzz: calls per function (accepted/refused):");
    for (int f = 0; f < N_FUNCTIONS; f++)
        printf(" %s %ld (%ld/%ld)", function_names[f] + 4, shared->calls[f], shared->accepted[f], shared->refused[f]);
    printf("\nfmu_fuzz: %ld violations in %d classes\n", shared->violations, shared->n_classes);
    for (int k = 0; k < shared->n_classes; k++)
        printf("  class %d: %ld x, first seed %ld: %s\n", k + 1, shared->classes[k].count, shared->classes[k].first_seed,
               shared->classes[k].key);
    dlclose(lib);
    return shared->violations ? 1 : 0;
}
