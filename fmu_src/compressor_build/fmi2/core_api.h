/* The interface between the FMU's FMI 2.0 entry points (fmi2_entry.c: no Python) and its Python
 * core (python_core.c: embeds CPython, knows nothing of FMI). Plain C types only.
 *
 * fmi2_entry.c is the binary a host loads (binaries/linux64/<modelIdentifier>.so). It finds and
 * loads a Python runtime with its symbols global, then opens python_core.so beside itself, whose
 * undefined Python symbols resolve against that runtime, and takes this table from it. On win64
 * (binaries/win64/<modelIdentifier>.dll) python_core.dll imports python3XY.dll by name, which
 * binds to the one loaded before it.
 */
#ifndef CORE_API_H
#define CORE_API_H

#include <stddef.h>

#define CORE_API_VERSION 1

/* The codes shared with the Python side (compressor_fmi/runtime.py's CODE_TABLES), generated into
 * the build folder: core_result, a call's outcome: CORE_OK; CORE_WARNING (done, something logged);
 * CORE_DISCARD (not done, the instance is unchanged and usable: retry with another step or other
 * inputs); CORE_ERROR (the instance is unusable); core_type (CORE_REAL .. CORE_STRING),
 * core_causality (CAUSALITY_*) and core_variability (VARIABILITY_*) of a variable. */
#include "core_codes.h"

typedef struct {
    unsigned int vr;
    int type;         /* core_type */
    int causality;    /* core_causality */
    int variability;  /* core_variability */
} core_variable;

/* a message of the model for the host: status 0 ok .. 3 error, its category, the text */
typedef void (*core_logger)(void *env, int status, const char *category, const char *message);

typedef struct {
    int version;  /* CORE_API_VERSION */
    /* Start CPython in this process unless one runs; program: the Python executable whose prefix,
     * site-packages and virtual environment to use. 0 on success, else the reason in err. */
    int (*start)(const char *program, char *err, size_t err_size);
    /* Open the slave of the FMU whose resources folder is `resources`; NULL after a logged reason. */
    void *(*instantiate)(const char *resources, const char *instance_name, int visible,
                         core_logger log, void *env);
    /* The slave's variables (an array owned by the slave), sorted by value reference. */
    int (*variables)(void *slave, const core_variable **vars, size_t *count);
    core_result (*setup)(void *slave, double start, int has_stop, double stop, int has_tolerance,
                         double tolerance);
    core_result (*enter_initialization)(void *slave);
    core_result (*exit_initialization)(void *slave);
    core_result (*do_step)(void *slave, double t, double h);
    core_result (*terminate)(void *slave);
    /* values: double[], int[], int[] (booleans) or const char *[] (valid until the next call); Real
     * outputs the slave lets the core keep are answered from its copy (python_core.c) */
    core_result (*get)(void *slave, int type, const unsigned int *vr, size_t n, void *values);
    core_result (*set)(void *slave, int type, const unsigned int *vr, size_t n, const void *values);
    core_result (*get_state)(void *slave, void **state);
    core_result (*set_state)(void *slave, void *state);
    void (*free_state)(void *state);
    /* bytes stay valid while the state lives */
    core_result (*serialize)(void *slave, void *state, const char **bytes, size_t *size);
    core_result (*deserialize)(void *slave, const char *bytes, size_t size, void **state);
    void (*free_slave)(void *slave);
} core_api;

/* python_core.so (python_core.dll) exports this one symbol */
#ifdef _WIN32
#define CORE_EXPORT __declspec(dllexport)
#else
#define CORE_EXPORT __attribute__((visibility("default")))
#endif
typedef const core_api *(*core_api_function)(void);
#define CORE_API_SYMBOL "fmu_python_core_api"

#endif
