/*
 * What the FMU's C test programs (tools/fmu_fuzz, tools/fmu_leak_harness) both need to load and
 * drive an unpacked FMU: the FMI 2.0 C types, resolving its fmi2 functions, the robots' crouch poses from its
 * resources folder and the file:// URI of that folder. Header-only (every function static), so
 * each program stays one compile command; include it after the system headers it names below.
 *
 * Needs: <dlfcn.h>, <stddef.h>, <stdio.h>, <stdlib.h>, <string.h>.
 */
#ifndef FMU_HARNESS_COMMON_H
#define FMU_HARNESS_COMMON_H

/* The FMI 2.0 types, written out (the standard's headers are not installed here). fmi2Status
 * is an int, not the header's enum, so that an invalid status value returned by the FMU can be
 * seen and judged. */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Byte;
typedef const char *fmi2String;
typedef int fmi2Status; /* an enum in the header; int here so that invalid values can be seen */
typedef int fmi2Type;
typedef int fmi2StatusKind;
enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
enum { fmi2ModelExchange, fmi2CoSimulation };
enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated };

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* A function of the FMU's shared library; exits with a message if it is missing, because a
 * harness cannot test an FMU that lacks part of the FMI 2.0 API. */
static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "missing symbol %s: %s\n", name, dlerror());
        exit(1);
    }
    return f;
}

/* The 12 numbers of `crouch_joint_angles = [ ... ]` in a robot TOML (comments skipped). */
static int read_crouch(const char *path, double q[12]) {
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[1024];
    int n = 0, inside = 0;
    while (n < 12 && fgets(line, sizeof line, f)) {
        char *p = line;
        if (!inside) {
            if (strncmp(line, "crouch_joint_angles", 19) != 0 || !(p = strchr(line, '['))) continue;
            inside = 1;
            p++;
        }
        char *hash = strchr(p, '#');
        if (hash) *hash = '\0';
        while (n < 12 && *p) {
            char *end;
            double x = strtod(p, &end);
            if (end == p) {
                p++;
                continue;
            }
            q[n++] = x;
            p = end;
        }
    }
    fclose(f);
    return n == 12;
}

/* file:// URI of an absolute path, percent-encoding everything but unreserved characters and
 * '/' (with `all`, everything but '/', which an escape would turn into part of a name). */
static void file_uri(const char *path, char *uri, size_t size, int all) {
    size_t k = (size_t)snprintf(uri, size, "file://");
    for (const unsigned char *p = (const unsigned char *)path; *p && k + 4 < size; p++) {
        if (*p == '/' || (!all && ((*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') ||
                                   (*p >= '0' && *p <= '9') || strchr("-._~", *p))))
            uri[k++] = (char)*p;
        else
            k += (size_t)snprintf(uri + k, size - k, "%%%02X", *p);
    }
    uri[k] = '\0';
}

#endif
