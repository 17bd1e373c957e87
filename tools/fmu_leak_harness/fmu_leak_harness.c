/*
 * Leak harness for the Animal Gaits FMU: loads binaries/linux64/AnimalGaits.so of an unpacked
 * FMU with dlopen and drives N instantiate / initialize / step / free cycles through the plain
 * FMI 2.0 C API, including the error paths (wrong GUID, NaN input then fmi2Reset, illegal call,
 * FMU states left for fmi2FreeInstance to free). Meant to run under
 *
 *     valgrind --leak-check=full --errors-for-leak-kinds=definite --error-exitcode=1 \
 *         fmu_leak_harness target/fmu/AnimalGaits 100
 *
 * (`make valgrind-fmu`). Exit 0 if every call returned what it should, 1 otherwise.
 * The FMI 2.0 types are in tools/fmu_harness_common/fmu_harness_common.h.
 */
#define _XOPEN_SOURCE 700
#include <dlfcn.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../fmu_harness_common/fmu_harness_common.h"

typedef fmi2Component (*InstantiateFn)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                       const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstanceFn)(fmi2Component);
typedef fmi2Status (*SetupExperimentFn)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*ComponentFn)(fmi2Component);
typedef fmi2Status (*GetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetRealFn)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*GetStringFn)(fmi2Component, const fmi2ValueReference *, size_t, fmi2String *);
typedef fmi2Status (*SetStringFn)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2String *);
typedef fmi2Status (*DoStepFn)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*GetStateFn)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*SetStateFn)(fmi2Component, fmi2FMUstate);

static struct {
    InstantiateFn instantiate;
    FreeInstanceFn free_instance;
    SetupExperimentFn setup_experiment;
    ComponentFn enter_init, exit_init, terminate, reset;
    GetRealFn get_real;
    SetRealFn set_real;
    GetStringFn get_string;
    SetStringFn set_string;
    DoStepFn do_step;
    GetStateFn get_state, free_state;
    SetStateFn set_state;
} fmi;

static int messages, failures;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
    char text[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    if (messages++ < 8) /* a sample; every message is formatted, so valgrind sees every call */
        fprintf(stderr, "  [%s %d %s] %s\n", name, (int)status, category, text);
    (void)env;
}

#define EXPECT(call, want)                                                                         \
    do {                                                                                           \
        fmi2Status got_ = (call);                                                                  \
        if (got_ != (want)) {                                                                      \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d\n", __FILE__, __LINE__, #call,      \
                    (int)got_, (int)(want));                                                       \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

/* guid="..." from modelDescription.xml. */
static int read_guid(const char *path, char *guid, size_t size) {
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[4096];
    int found = 0;
    while (!found && fgets(line, sizeof line, f)) {
        char *start = strstr(line, "guid=\"");
        if (!start) continue;
        start += 6;
        char *end = strchr(start, '"');
        if (end && (size_t)(end - start) < size) {
            memcpy(guid, start, (size_t)(end - start));
            guid[end - start] = '\0';
            found = 1;
        }
    }
    fclose(f);
    return found;
}

enum { VR_QUAT = 6, VR_Q = 16, VR_TAU = 40, VR_KP = 52, VR_ROBOT = 0 };

static void cycle(int k, const char *guid, const char *uri, const double crouch[12]) {
    static const char *robots[] = {"a1", "aliengo", "laikago"};
    fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    char name[32];
    snprintf(name, sizeof name, "leak%d", k);

    if (k % 10 == 0) { /* wrong GUID: NULL, and nothing left allocated */
        if (fmi.instantiate(name, fmi2CoSimulation, "{wrong}", uri, &callbacks, 0, 0) != NULL) {
            fprintf(stderr, "instantiate with a wrong GUID did not fail\n");
            failures++;
        }
    }
    fmi2Component c = fmi.instantiate(name, fmi2CoSimulation, guid, uri, &callbacks, 0, k == 0);
    if (!c) {
        fprintf(stderr, "cycle %d: instantiate failed\n", k);
        failures++;
        return;
    }
    fmi2ValueReference vr_robot = VR_ROBOT, vr_kp = VR_KP, vr_q[12], vr_tau[12], vr_quat = VR_QUAT;
    for (int j = 0; j < 12; j++) vr_q[j] = VR_Q + j, vr_tau[j] = VR_TAU + j;
    fmi2String robot = robots[k % 3];
    double kp = 80.0 + k % 7, one = 1.0, tau[12];

    for (int run = 0; run < (k % 4 == 1 ? 2 : 1); run++) {
        EXPECT(fmi.setup_experiment(c, 0, 0.0, 0.0, 1, 1.0), fmi2OK);
        EXPECT(fmi.set_string(c, &vr_robot, 1, &robot), fmi2OK);
        EXPECT(fmi.set_real(c, &vr_kp, 1, &kp), fmi2OK);
        EXPECT(fmi.enter_init(c), fmi2OK);
        EXPECT(fmi.set_real(c, vr_q, 12, crouch), fmi2OK);
        EXPECT(fmi.set_real(c, &vr_quat, 1, &one), fmi2OK);
        EXPECT(fmi.exit_init(c), fmi2OK);
        if (k % 4 == 1 && run == 0) { /* error path: NaN input, illegal call, then fmi2Reset */
            double nan = NAN;
            EXPECT(fmi.set_real(c, vr_q, 1, &nan), fmi2Error);
            EXPECT(fmi.enter_init(c), fmi2Error);
            EXPECT(fmi.reset(c), fmi2OK);
            continue;
        }
        fmi2FMUstate saved = NULL, kept = NULL;
        for (int n = 0; n < 48; n++) {
            EXPECT(fmi.do_step(c, n / 480.0, 1 / 480.0, 1), fmi2OK);
            EXPECT(fmi.get_real(c, vr_tau, 12, tau), fmi2OK);
            EXPECT(fmi.set_real(c, vr_q, 12, crouch), fmi2OK);
            if (n == 10) EXPECT(fmi.get_state(c, &saved), fmi2OK);
            if (n == 20) EXPECT(fmi.get_state(c, &saved), fmi2OK); /* reuse */
            if (n == 30 && k % 2 == 0) EXPECT(fmi.get_state(c, &kept), fmi2OK); /* freed by FreeInstance */
        }
        EXPECT(fmi.set_state(c, saved), fmi2OK);
        EXPECT(fmi.do_step(c, 21 / 480.0, 1 / 480.0, 1), fmi2OK);
        EXPECT(fmi.free_state(c, &saved), fmi2OK);
        fmi2String got = NULL;
        EXPECT(fmi.get_string(c, &vr_robot, 1, &got), fmi2OK);
        if (!got || strcmp(got, robot) != 0) {
            fprintf(stderr, "cycle %d: robot reads back as %s\n", k, got ? got : "NULL");
            failures++;
        }
        EXPECT(fmi.terminate(c), fmi2OK);
        (void)kept;
    }
    fmi.free_instance(c);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s UNPACKED_FMU_DIR [CYCLES]\n", argv[0]);
        return 2;
    }
    int cycles = argc > 2 ? atoi(argv[2]) : 100;
    char dir[PATH_MAX], path[PATH_MAX + 64], guid[128], uri[4 * PATH_MAX];
    if (!realpath(argv[1], dir)) {
        perror(argv[1]);
        return 2;
    }
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    if (!read_guid(path, guid, sizeof guid)) {
        fprintf(stderr, "no guid in %s (run `make fmu`)\n", path);
        return 2;
    }
    double crouch[12];
    snprintf(path, sizeof path, "%s/resources/robots/a1.toml", dir);
    if (!read_crouch(path, crouch)) {
        fprintf(stderr, "no crouch_joint_angles in %s\n", path);
        return 2;
    }
    snprintf(path, sizeof path, "%s/resources", dir);
    file_uri(path, uri, sizeof uri, 0);
    snprintf(path, sizeof path, "%s/binaries/linux64/AnimalGaits.so", dir);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    fmi.instantiate = (InstantiateFn)symbol(lib, "fmi2Instantiate");
    fmi.free_instance = (FreeInstanceFn)symbol(lib, "fmi2FreeInstance");
    fmi.setup_experiment = (SetupExperimentFn)symbol(lib, "fmi2SetupExperiment");
    fmi.enter_init = (ComponentFn)symbol(lib, "fmi2EnterInitializationMode");
    fmi.exit_init = (ComponentFn)symbol(lib, "fmi2ExitInitializationMode");
    fmi.terminate = (ComponentFn)symbol(lib, "fmi2Terminate");
    fmi.reset = (ComponentFn)symbol(lib, "fmi2Reset");
    fmi.get_real = (GetRealFn)symbol(lib, "fmi2GetReal");
    fmi.set_real = (SetRealFn)symbol(lib, "fmi2SetReal");
    fmi.get_string = (GetStringFn)symbol(lib, "fmi2GetString");
    fmi.set_string = (SetStringFn)symbol(lib, "fmi2SetString");
    fmi.do_step = (DoStepFn)symbol(lib, "fmi2DoStep");
    fmi.get_state = (GetStateFn)symbol(lib, "fmi2GetFMUstate");
    fmi.free_state = (GetStateFn)symbol(lib, "fmi2FreeFMUstate");
    fmi.set_state = (SetStateFn)symbol(lib, "fmi2SetFMUstate");

    for (int k = 0; k < cycles; k++) cycle(k, guid, uri, crouch);
    dlclose(lib);
    printf("fmu_leak_harness: %d cycles, %d logger messages, %d unexpected results\n", cycles, messages, failures);
    return failures ? 1 : 0;
}
