/* A minimal FMI 2.0 co-simulation host in C: loads an unzipped FMU, runs it with a fixed
 * communication step and prints chosen Real outputs as CSV. It stands for the non-Python tools
 * (OMSimulator, Dymola, Simulink) that load compressor.fmu: the FMU needs no preparation of the
 * host's environment. Communication points are start + k h (as fmpy takes them), so the outputs
 * equal fmpy's bit for bit.
 *
 *   cc -o fmi2_host fmi2_host.c -ldl
 *   ./fmi2_host UNZIPPED_DIR MODEL_IDENTIFIER GUID STOP_TIME STEP VR [VR ...]
 *
 * Windows (binaries/win64; UNZIPPED_DIR as C:/dir, with '/'):
 *   x86_64-w64-mingw32-gcc -o fmi2_host.exe fmi2_host.c
 */
#ifdef _WIN32
#include <windows.h>
#define BINARY "binaries/win64/%s.dll"
#define URI "file:///%s/resources"
static void *dlopen_file(const char *path) { return (void *)LoadLibraryExA(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH); }
static void *dlsym(void *lib, const char *name) {
    FARPROC f = GetProcAddress((HMODULE)lib, name);
    void *p;
    memcpy(&p, &f, sizeof p);
    return p;
}
static const char *dlerror(void) { return "LoadLibraryEx failed"; }
#else
#include <dlfcn.h>
#define BINARY "binaries/linux64/%s.so"
#define URI "file://%s/resources"
static void *dlopen_file(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
#endif
#include <string.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status; /* 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal */
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s status %d %s] ", name, status, category);
    va_start(args, message);
    vfprintf(stderr, message, args); /* the FMI logger receives a printf format */
    va_end(args);
    fputc('\n', stderr);
}

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}

int main(int argc, char **argv) {
    if (argc < 7) { fprintf(stderr, "usage: %s DIR ID GUID STOP STEP VR...\n", argv[0]); return 2; }
    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/" BINARY, argv[1], argv[2]);
    snprintf(uri, sizeof uri, URI, argv[1]);
#ifdef _WIN32
    for (char *c = path; *c; c++) if (*c == '/') *c = '\\';
#endif
    void *lib = dlopen_file(path);
    if (!lib) { fprintf(stderr, "dlopen failed: %s\n", dlerror()); return 3; }
    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int) = symbol(lib, "fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double) = symbol(lib, "fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = symbol(lib, "fmi2EnterInitializationMode");
    fmi2Status (*exit_init)(fmi2Component) = symbol(lib, "fmi2ExitInitializationMode");
    fmi2Status (*do_step)(fmi2Component, double, double, int) = symbol(lib, "fmi2DoStep");
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, double *) = symbol(lib, "fmi2GetReal");
    fmi2Status (*terminate)(fmi2Component) = symbol(lib, "fmi2Terminate");
    void (*free_instance)(fmi2Component) = symbol(lib, "fmi2FreeInstance");
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = instantiate("host", 1, argv[3], uri, &callbacks, 0, 1);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 4; }
    double stop = atof(argv[4]), h = atof(argv[5]);
    int n = argc - 6;
    fmi2ValueReference vr[64];
    double value[64];
    for (int i = 0; i < n && i < 64; i++) vr[i] = (fmi2ValueReference)atoi(argv[6 + i]);
    if (setup(c, 0, 0.0, 0.0, 0, 0.0) > 1 || enter(c) > 1 || exit_init(c) > 1) { fprintf(stderr, "initialisation failed\n"); return 5; }
    int status = 0;
    for (long k = 0; k * h < stop - 1e-12; k++) {
        status = do_step(c, k * h, (k + 1) * h - k * h, 1);
        if (status > 1) { fprintf(stderr, "fmi2DoStep returned %d\n", status); break; }
        get_real(c, vr, (size_t)n, value);
        printf("%.9g", (k + 1) * h);
        for (int i = 0; i < n; i++) printf(",%.17g", value[i]);
        printf("\n");
    }
    terminate(c);
    free_instance(c);
    return status > 1 ? 6 : 0;
}
