/* The FMU's Python core: CPython embedded, driving the pythonfmu slave through compressor_fmi/runtime.py.
 *
 * Compiled against the build Python's headers but not linked to libpython: fmi2_entry.c loads it
 * only once a Python runtime's symbols are global in the process. Every call holds the GIL
 * (PyGILState), so any host thread may call; every call drains the slave's log queue into the
 * host's logger. The Python side (runtime.py's Bridge) turns exceptions into logged results; an
 * exception that still reaches this file is logged here as an internal error. Nothing here runs
 * at process exit, and the interpreter is never finalised (numpy cannot be re-initialised).
 *
 * The output cache: the slave names the Real outputs the binary may keep (Bridge.cached_outputs).
 * After each exit_initialization, do_step and set_state that succeeds, one call of the slave's
 * output_values hands all their values over (a sequence of floats); `get` answers a Real request made only of them
 * from that copy, without the GIL or Python. Any other call into the slave but a getter or a state
 * query (a setter, setup, enter, terminate, a failed step) marks the copy stale first, and requests
 * go to the getters, as without a cache, until the next refresh: the values a host reads are those
 * the getters would return, failures included.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core_api.h"

#define RUNTIME_FILE "compressor_fmi/runtime.py"   /* in the resources folder: the Python side of this core */

typedef struct {
    PyObject *bridge;
    PyObject *queue;      /* the slave's log queue (a list), drained after every call */
    PyObject *strings;    /* the strings of the last getString, alive until the next */
    PyObject *getters[4]; /* the slave's bound methods get_real .. get_string, called directly */
    core_logger log;
    void *env;
    core_variable *vars;
    size_t nvars;
    PyObject *publish;    /* the slave's bound method output_values: all cached values, in order */
    int *slot;            /* per variable of vars: its index in cached, or -1 */
    double *cached;       /* the cached outputs' values (Bridge.cached_outputs order) */
    size_t ncached;
    int current;          /* cached holds what the getters return now */
} slave;

typedef struct { PyObject *value; PyObject *bytes; } state;

static const char *GETTERS[] = {"get_real", "get_integer", "get_boolean", "get_string"};

static void say(slave *s, int status, const char *category, const char *text) {
    if (s->log) s->log(s->env, status, category, text);
}

/* the pending Python exception as "message (TypeName)", cleared */
static void take_exception(char *text, size_t size) {
    PyObject *type, *value, *trace;
    PyErr_Fetch(&type, &value, &trace);
    PyErr_NormalizeException(&type, &value, &trace);
    PyObject *str = value ? PyObject_Str(value) : NULL;
    const char *utf8 = str ? PyUnicode_AsUTF8(str) : NULL;
    snprintf(text, size, "%s (%s)", utf8 ? utf8 : "?", type ? ((PyTypeObject *)type)->tp_name : "?");
    PyErr_Clear();
    Py_XDECREF(str);
    Py_XDECREF(type);
    Py_XDECREF(value);
    Py_XDECREF(trace);
}

/* the pending exception as an internal-error message */
static void report_exception(slave *s, const char *where) {
    char text[3072], message[4096];
    take_exception(text, sizeof text);
    snprintf(message, sizeof message, "%s: internal error: %s", where, text);
    say(s, CORE_ERROR, "logInternal", message);
}

/* pass the slave's queued messages (status, category, text) to the host */
static void drain(slave *s) {
    if (!s->queue || !PyList_Check(s->queue) || PyList_GET_SIZE(s->queue) == 0) return;
    PyObject *items = PyObject_CallMethod(s->bridge, "drain", NULL);
    if (!items || !PyList_Check(items)) { Py_XDECREF(items); report_exception(s, "log"); return; }
    for (Py_ssize_t i = 0; i < PyList_GET_SIZE(items); i++) {
        PyObject *item = PyList_GET_ITEM(items, i);
        int status;
        const char *category, *text;
        if (PyArg_ParseTuple(item, "iss", &status, &category, &text)) say(s, status, category, text);
        else PyErr_Clear();
    }
    Py_DECREF(items);
}

/* a bridge method's result: an int status, or an exception reported as an error */
static core_result result_of(slave *s, PyObject *result, const char *where) {
    core_result r = CORE_ERROR;
    if (!result) report_exception(s, where);
    else {
        long v = PyLong_AsLong(result);
        if (v == -1 && PyErr_Occurred()) report_exception(s, where);
        else r = (v >= CORE_OK && v <= CORE_ERROR) ? (core_result)v : CORE_ERROR;
        Py_DECREF(result);
    }
    drain(s);
    return r;
}

/* ------------------------------------------------------------------ runtime */
static int start(const char *program, char *err, size_t err_size) {
    if (Py_IsInitialized()) return 0;
    PyConfig config;
    PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0;   /* the host's signals stay the host's */
    config.parse_argv = 0;
    PyStatus status = PyConfig_SetBytesString(&config, &config.program_name, program);
    if (!PyStatus_Exception(status)) status = Py_InitializeFromConfig(&config);
    PyConfig_Clear(&config);
    if (PyStatus_Exception(status)) {
        snprintf(err, err_size, "cannot start Python from %s: %s", program, status.err_msg ? status.err_msg : "?");
        return 1;
    }
    PyEval_SaveThread();   /* release the GIL: every call takes it with PyGILState_Ensure */
    return 0;
}

/* ------------------------------------------------------------------ slaves */
static void free_slave(void *p) {
    slave *s = p;
    if (!s) return;
    PyGILState_STATE gil = PyGILState_Ensure();
    if (s->bridge) {
        PyObject *r = PyObject_CallMethod(s->bridge, "free", NULL);
        if (!r) report_exception(s, "fmi2FreeInstance");
        Py_XDECREF(r);
        drain(s);
    }
    for (int k = 0; k < 4; k++) Py_XDECREF(s->getters[k]);
    Py_XDECREF(s->publish);
    Py_XDECREF(s->strings);
    Py_XDECREF(s->queue);
    Py_XDECREF(s->bridge);
    PyGILState_Release(gil);
    free(s->vars);
    free(s->slot);
    free(s->cached);
    free(s);
}

static int read_variables(slave *s) {
    PyObject *table = PyObject_CallMethod(s->bridge, "variables", NULL);
    if (table && !PyList_Check(table)) PyErr_SetString(PyExc_TypeError, "the variable table is not a list");
    if (!table || !PyList_Check(table)) { Py_XDECREF(table); return 1; }
    s->nvars = (size_t)PyList_GET_SIZE(table);
    s->vars = calloc(s->nvars ? s->nvars : 1, sizeof *s->vars);
    int bad = s->vars == NULL;
    for (size_t i = 0; !bad && i < s->nvars; i++) {
        core_variable *v = &s->vars[i];
        bad = !PyArg_ParseTuple(PyList_GET_ITEM(table, (Py_ssize_t)i), "Iiii", &v->vr, &v->type, &v->causality,
                                &v->variability);
    }
    Py_DECREF(table);
    return bad;
}

static const core_variable *find_variable(const slave *s, unsigned int vr, size_t *index) {
    size_t lo = 0, hi = s->nvars;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (s->vars[mid].vr == vr) { *index = mid; return &s->vars[mid]; }
        if (s->vars[mid].vr < vr) lo = mid + 1; else hi = mid;
    }
    return NULL;
}

/* the outputs the slave lets this core keep (after read_variables); 1 with a Python exception set */
static int read_cached(slave *s) {
    PyObject *list = PyObject_CallMethod(s->bridge, "cached_outputs", NULL);
    if (list && !PyList_Check(list)) PyErr_SetString(PyExc_TypeError, "the cached outputs are not a list");
    if (!list || !PyList_Check(list)) { Py_XDECREF(list); return 1; }
    s->ncached = (size_t)PyList_GET_SIZE(list);
    s->slot = malloc((s->nvars ? s->nvars : 1) * sizeof *s->slot);
    s->cached = calloc(s->ncached ? s->ncached : 1, sizeof *s->cached);
    PyObject *model = PyObject_GetAttrString(s->bridge, "slave");
    s->publish = model ? PyObject_GetAttrString(model, "output_values") : NULL;
    Py_XDECREF(model);
    if (s->publish && (!s->slot || !s->cached)) PyErr_NoMemory();
    int bad = !s->slot || !s->cached || !s->publish;
    for (size_t i = 0; !bad && i < s->nvars; i++) s->slot[i] = -1;
    for (size_t k = 0; !bad && k < s->ncached; k++) {
        unsigned long vr = PyLong_AsUnsignedLong(PyList_GET_ITEM(list, (Py_ssize_t)k));
        size_t index = 0;
        const core_variable *v = PyErr_Occurred() ? NULL : find_variable(s, (unsigned int)vr, &index);
        if (!v || v->type != CORE_REAL || s->slot[index] >= 0) {
            if (!PyErr_Occurred())
                PyErr_Format(PyExc_ValueError, "cached output %lu is no Real variable of the slave, or named twice",
                             vr);
            bad = 1;
        } else s->slot[index] = (int)k;
    }
    Py_DECREF(list);
    return bad;
}

/* take the cached outputs' values from the slave: one call, all of them (with the GIL) */
static void refresh(slave *s) {
    s->current = 0;
    if (!s->ncached) return;
    PyObject *values = PyObject_CallNoArgs(s->publish);
    PyObject *fast = values ? PySequence_Fast(values, "output_values gave no sequence") : NULL;
    if (fast && (size_t)PySequence_Fast_GET_SIZE(fast) == s->ncached) {
        PyObject **items = PySequence_Fast_ITEMS(fast);
        size_t k = 0;
        for (; k < s->ncached; k++) {   /* the conversion of the getters' float() */
            double v = PyFloat_AsDouble(items[k]);
            if (v == -1.0 && PyErr_Occurred()) break;
            s->cached[k] = v;
        }
        s->current = k == s->ncached;
    }
    PyErr_Clear();   /* no copy (a getter failed): the getters report it when a host reads */
    Py_XDECREF(fast);
    Py_XDECREF(values);
}

/* a Real request made only of cached outputs, answered from the copy while it is current */
static int from_cache(const slave *s, const unsigned int *vr, size_t n, double *values) {
    if (!s->current) return 0;
    for (size_t i = 0; i < n; i++) {
        size_t index;
        if (!find_variable(s, vr[i], &index) || s->slot[index] < 0) return 0;
        values[i] = s->cached[s->slot[index]];
    }
    return 1;
}

/* RUNTIME_FILE of this FMU's resources, run as a fresh module, opens the slave */
static void *instantiate(const char *resources, const char *instance_name, int visible, core_logger log, void *env) {
    slave *s = calloc(1, sizeof *s);
    if (!s) { log(env, CORE_ERROR, "logStatusError", "fmi2Instantiate: out of memory"); return NULL; }
    s->log = log;
    s->env = env;
    PyGILState_STATE gil = PyGILState_Ensure();
    char path[4096];
    snprintf(path, sizeof path, "%s/" RUNTIME_FILE, resources);
    PyObject *source = NULL, *code = NULL, *globals = NULL, *open = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(path, sizeof path, "fmi2Instantiate: the FMU has no %s/" RUNTIME_FILE, resources);
        say(s, CORE_ERROR, "logStatusError", path);
        goto fail;
    }
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = size >= 0 ? malloc((size_t)size + 1) : NULL;
    size_t got = text ? fread(text, 1, (size_t)size, f) : 0;
    fclose(f);
    if (!text) {
        say(s, CORE_ERROR, "logStatusError", "fmi2Instantiate: cannot read the FMU's " RUNTIME_FILE);
        goto fail;
    }
    text[got] = '\0';
    code = Py_CompileString(text, path, Py_file_input);
    free(text);
    globals = PyDict_New();
    if (!code || !globals || PyDict_SetItemString(globals, "__builtins__", PyEval_GetBuiltins())) goto error;
    PyObject *name = PyUnicode_FromString("compressor_fmi_runtime");
    if (!name || PyDict_SetItemString(globals, "__name__", name)) { Py_XDECREF(name); goto error; }
    Py_DECREF(name);
    source = PyEval_EvalCode(code, globals, globals);
    if (!source) goto error;
    open = PyDict_GetItemString(globals, "open_slave");   /* borrowed */
    if (!open) goto error;
    s->bridge = PyObject_CallFunction(open, "ssi", resources, instance_name, visible);
    if (!s->bridge) goto error;
    s->queue = PyObject_GetAttrString(s->bridge, "queue");
    PyObject *model = s->queue ? PyObject_GetAttrString(s->bridge, "slave") : NULL;   /* the getters: its own */
    for (int k = 0; k < 4 && model; k++)
        if (!(s->getters[k] = PyObject_GetAttrString(model, GETTERS[k]))) { Py_DECREF(model); goto error; }
    Py_XDECREF(model);
    if (!model || read_variables(s) || read_cached(s)) goto error;
    drain(s);
    Py_XDECREF(source);
    Py_XDECREF(code);
    Py_XDECREF(globals);
    PyGILState_Release(gil);
    return s;
error:
    if (PyErr_Occurred()) {   /* open_slave's own refusals (a missing numpy, another build) are its message */
        char text[3072], message[4096];
        take_exception(text, sizeof text);
        snprintf(message, sizeof message, "fmi2Instantiate: %s", text);
        say(s, CORE_ERROR, "logStatusError", message);
    }
fail:
    Py_XDECREF(source);
    Py_XDECREF(code);
    Py_XDECREF(globals);
    if (s->bridge) drain(s);
    PyGILState_Release(gil);
    free_slave(s);
    return NULL;
}

static int variables(void *p, const core_variable **vars, size_t *count) {
    slave *s = p;
    *vars = s->vars;
    *count = s->nvars;
    return 0;
}

/* one call of a bridge method returning a status; the cached outputs are stale from its start,
 * and current again after it if it succeeded and `refreshes` */
#define CALL(where, refreshes, ...) do { \
        s->current = 0; \
        PyGILState_STATE gil = PyGILState_Ensure(); \
        core_result r = result_of(s, PyObject_CallMethod(s->bridge, __VA_ARGS__), where); \
        if ((refreshes) && r <= CORE_WARNING) refresh(s); \
        PyGILState_Release(gil); \
        return r; \
    } while (0)

static core_result setup(void *p, double start_time, int has_stop, double stop, int has_tol, double tol) {
    slave *s = p;
    s->current = 0;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *stop_obj = has_stop ? PyFloat_FromDouble(stop) : Py_NewRef(Py_None);
    PyObject *tol_obj = has_tol ? PyFloat_FromDouble(tol) : Py_NewRef(Py_None);
    core_result r = result_of(s, PyObject_CallMethod(s->bridge, "setup", "dOO", start_time, stop_obj, tol_obj),
                              "fmi2SetupExperiment");
    Py_XDECREF(stop_obj);
    Py_XDECREF(tol_obj);
    PyGILState_Release(gil);
    return r;
}

static core_result enter_initialization(void *p) { slave *s = p; CALL("fmi2EnterInitializationMode", 0, "enter", NULL); }
static core_result exit_initialization(void *p) { slave *s = p; CALL("fmi2ExitInitializationMode", 1, "exit", NULL); }
static core_result do_step(void *p, double t, double h) { slave *s = p; CALL("fmi2DoStep", 1, "do_step", "dd", t, h); }
static core_result terminate(void *p) { slave *s = p; CALL("fmi2Terminate", 0, "terminate", NULL); }

static PyObject *reference_list(const unsigned int *vr, size_t n) {
    PyObject *list = PyList_New((Py_ssize_t)n);
    for (size_t i = 0; list && i < n; i++) {
        PyObject *item = PyLong_FromUnsignedLong(vr[i]);
        if (!item) { Py_DECREF(list); return NULL; }
        PyList_SET_ITEM(list, (Py_ssize_t)i, item);
    }
    return list;
}

static core_result get(void *p, int type, const unsigned int *vr, size_t n, void *values) {
    slave *s = p;
    core_result r = CORE_OK;
    if (type == CORE_REAL && from_cache(s, vr, n, values)) return CORE_OK;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *refs = reference_list(vr, n);
    PyObject *got = refs ? PyObject_CallOneArg(s->getters[type], refs) : NULL;
    Py_XDECREF(refs);
    if (!got || !PyList_Check(got) || (size_t)PyList_GET_SIZE(got) != n) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "the getter returned no list of the values asked");
        r = CORE_ERROR;
    } else if (type == CORE_REAL) {
        for (size_t i = 0; i < n && r == CORE_OK; i++) {
            ((double *)values)[i] = PyFloat_AsDouble(PyList_GET_ITEM(got, (Py_ssize_t)i));
            if (PyErr_Occurred()) r = CORE_ERROR;
        }
    } else if (type == CORE_STRING) {
        Py_XSETREF(s->strings, Py_NewRef(got));
        for (size_t i = 0; i < n && r == CORE_OK; i++) {
            ((const char **)values)[i] = PyUnicode_AsUTF8(PyList_GET_ITEM(got, (Py_ssize_t)i));
            if (!((const char **)values)[i]) r = CORE_ERROR;
        }
    } else {
        for (size_t i = 0; i < n && r == CORE_OK; i++) {
            long v = PyLong_AsLong(PyList_GET_ITEM(got, (Py_ssize_t)i));
            if (v == -1 && PyErr_Occurred()) r = CORE_ERROR;
            else ((int *)values)[i] = (int)v;
        }
    }
    if (r == CORE_ERROR) report_exception(s, GETTERS[type]);
    Py_XDECREF(got);
    drain(s);
    PyGILState_Release(gil);
    return r;
}

static PyObject *value_list(int type, const void *values, size_t n) {
    PyObject *list = PyList_New((Py_ssize_t)n);
    for (size_t i = 0; list && i < n; i++) {
        PyObject *item;
        if (type == CORE_REAL) item = PyFloat_FromDouble(((const double *)values)[i]);
        else if (type == CORE_INTEGER) item = PyLong_FromLong(((const int *)values)[i]);
        else if (type == CORE_BOOLEAN) item = PyBool_FromLong(((const int *)values)[i]);
        else item = PyUnicode_DecodeUTF8(((const char *const *)values)[i],
                                         (Py_ssize_t)strlen(((const char *const *)values)[i]), "replace");
        if (!item) { Py_DECREF(list); return NULL; }
        PyList_SET_ITEM(list, (Py_ssize_t)i, item);
    }
    return list;
}

static core_result set(void *p, int type, const unsigned int *vr, size_t n, const void *values) {
    slave *s = p;
    s->current = 0;   /* an output may depend on what is set (direct feedthrough) */
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *refs = reference_list(vr, n), *vals = value_list(type, values, n);
    PyObject *result = refs && vals ? PyObject_CallMethod(s->bridge, "set", "iOO", type, refs, vals) : NULL;
    core_result r = result_of(s, result, "fmi2Set");
    Py_XDECREF(refs);
    Py_XDECREF(vals);
    PyGILState_Release(gil);
    return r;
}

/* ------------------------------------------------------------------ state */
static core_result get_state(void *p, void **out) {
    slave *s = p;
    core_result r = CORE_ERROR;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *value = PyObject_CallMethod(s->bridge, "get_state", NULL);
    state *st = value ? calloc(1, sizeof *st) : NULL;
    if (st) { st->value = value; *out = st; r = CORE_OK; }
    else if (value) Py_DECREF(value);
    else report_exception(s, "fmi2GetFMUstate");
    drain(s);
    PyGILState_Release(gil);
    return r;
}

static core_result set_state(void *p, void *in) {
    slave *s = p;
    state *st = in;
    s->current = 0;
    PyGILState_STATE gil = PyGILState_Ensure();
    core_result r = result_of(s, PyObject_CallMethod(s->bridge, "set_state", "O", st->value), "fmi2SetFMUstate");
    if (r <= CORE_WARNING) refresh(s);
    PyGILState_Release(gil);
    return r;
}

static void free_state(void *in) {
    state *st = in;
    if (!st) return;
    PyGILState_STATE gil = PyGILState_Ensure();
    Py_XDECREF(st->value);
    Py_XDECREF(st->bytes);
    PyGILState_Release(gil);
    free(st);
}

static core_result serialize(void *p, void *in, const char **bytes, size_t *size) {
    slave *s = p;
    state *st = in;
    core_result r = CORE_OK;
    PyGILState_STATE gil = PyGILState_Ensure();
    if (!st->bytes) st->bytes = PyObject_CallMethod(s->bridge, "to_bytes", "O", st->value);
    if (!st->bytes || !PyBytes_Check(st->bytes)) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "to_bytes gave no bytes");
        Py_CLEAR(st->bytes);
        report_exception(s, "fmi2SerializeFMUstate");
        r = CORE_ERROR;
    } else {
        *bytes = PyBytes_AS_STRING(st->bytes);
        *size = (size_t)PyBytes_GET_SIZE(st->bytes);
    }
    drain(s);
    PyGILState_Release(gil);
    return r;
}

static core_result deserialize(void *p, const char *bytes, size_t size, void **out) {
    slave *s = p;
    core_result r = CORE_ERROR;
    PyGILState_STATE gil = PyGILState_Ensure();
    PyObject *raw = PyBytes_FromStringAndSize(bytes, (Py_ssize_t)size);
    PyObject *value = raw ? PyObject_CallMethod(s->bridge, "from_bytes", "O", raw) : NULL;
    if (value == Py_None) Py_CLEAR(value);   /* refused: the bridge logged why */
    else if (!value) report_exception(s, "fmi2DeSerializeFMUstate");
    state *st = value ? calloc(1, sizeof *st) : NULL;
    if (st) { st->value = value; st->bytes = raw; raw = NULL; *out = st; r = CORE_OK; }
    else Py_XDECREF(value);
    Py_XDECREF(raw);
    drain(s);
    PyGILState_Release(gil);
    return r;
}

static const core_api API = {
    CORE_API_VERSION, start, instantiate, variables, setup, enter_initialization, exit_initialization,
    do_step, terminate, get, set, get_state, set_state, free_state, serialize, deserialize, free_slave,
};

CORE_EXPORT const core_api *fmu_python_core_api(void) { return &API; }
