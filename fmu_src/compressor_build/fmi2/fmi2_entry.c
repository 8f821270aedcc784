/* FMI 2.0 co-simulation entry points of the project's FMUs: the binary a host loads.
 *
 * It has no link to Python, so any FMI host (a C tool, a Python process) can load it. Each entry
 * point checks its arguments and the instance's state, logs what is wrong and returns fmi2Error;
 * then it calls one function of the Python core (core_api.h) and maps its result by map_status.
 * The Python runtime is the only process-wide state: the one already running in the process (a
 * Python host, same major.minor required), else the one a self-contained FMU carries in
 * resources/python/<platform>/, else the interpreter named by $COMPRESSOR_FMU_PYTHON, or recorded
 * at build time, or found again on PATH; loaded once and never finalised, so that nothing runs
 * at process exit. Messages reach the host's logger as data ("%s"), never as formats.
 *
 * fmu_build.h (written by build_fmu.py) gives FMU_GUID, PYTHON_VERSION ("3.11"), PYTHON_EXECUTABLE
 * and PYTHON_LIBRARY of the build (empty for a cross-compiled platform), CORE_FILE, the core's
 * file name beside this binary, and PLATFORM_NAME, CARRIED_PROGRAM and CARRIED_LIBRARY, where a
 * self-contained FMU's runtime is.
 *
 * Linux and Windows (win64, cross-compiled with mingw-w64) share this file; what differs (loading
 * a library, the lock, starting the Python probe, PATH, drive-letter paths) is in the small
 * "platform" section below and in resource_path, under _WIN32.
 */
#ifdef _WIN32
#define WIN32_LEAN_AND_MEAN
#include <windows.h>
#else
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>
#endif
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core_api.h"
#include "fmu_build.h"

/* ------------------------------------------------------------------ platform */
#ifdef _WIN32
#define PATH_SIZE 1024              /* the ANSI file functions used here stop at MAX_PATH anyway */
#define PATH_LIST_SEPARATOR ';'
#define PYTHON_DLL "python" PYTHON_VERSION_NODOT ".dll"
static const char *PYTHON_NAMES[] = {"python.exe", NULL};
typedef HMODULE library;
static SRWLOCK runtime_lock = SRWLOCK_INIT;   /* static initialisation: no constructor */
static void lock_runtime(void) { AcquireSRWLockExclusive(&runtime_lock); }
static void unlock_runtime(void) { ReleaseSRWLockExclusive(&runtime_lock); }
#else
#define PATH_SIZE PATH_MAX
#define PATH_LIST_SEPARATOR ':'
static const char *PYTHON_NAMES[] = {"python" PYTHON_VERSION, "python3", NULL};
typedef void *library;
static pthread_mutex_t runtime_lock = PTHREAD_MUTEX_INITIALIZER;
static void lock_runtime(void) { pthread_mutex_lock(&runtime_lock); }
static void unlock_runtime(void) { pthread_mutex_unlock(&runtime_lock); }
#endif

typedef void (*any_function)(void);

/* Load the library at `path`; global: its symbols serve libraries loaded later (Linux; on Windows
 * a DLL's imports bind by module name, and the folder of `path` is searched for its dependencies). */
static library open_library(const char *path, int global) {
#ifdef _WIN32
    (void)global;
    char native[PATH_SIZE];   /* LOAD_WITH_ALTERED_SEARCH_PATH wants an absolute path with '\\' */
    snprintf(native, sizeof native, "%s", path);
    for (char *c = native; *c; c++) if (*c == '/') *c = '\\';
    return LoadLibraryExA(native, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
#else
    return dlopen(path, RTLD_NOW | (global ? RTLD_GLOBAL : RTLD_LOCAL));
#endif
}

/* The reason the last open_library failed. */
static const char *library_error(char *text, size_t size) {
#ifdef _WIN32
    DWORD code = GetLastError();
    if (!FormatMessageA(FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, NULL, code, 0, text,
                        (DWORD)size, NULL))
        snprintf(text, size, "error %lu", (unsigned long)code);
    size_t n = strlen(text);
    while (n > 0 && (text[n - 1] == '\n' || text[n - 1] == '\r' || text[n - 1] == ' ')) text[--n] = '\0';
#else
    const char *e = dlerror();
    snprintf(text, size, "%s", e ? e : "?");
#endif
    return text;
}

static any_function library_symbol(library lib, const char *name) {
    any_function f;
#ifdef _WIN32
    FARPROC p = GetProcAddress(lib, name);
#else
    void *p = dlsym(lib, name);
#endif
    memcpy(&f, &p, sizeof f);
    return f;
}

/* A symbol of the Python runtime already in this process, if any (on Windows: of this build's
 * python3XY.dll, else of any other Python 3 DLL loaded, so that another version is refused with
 * the reason rather than a second runtime loaded beside it). */
static any_function python_symbol(const char *name) {
#ifdef _WIN32
    HMODULE python = GetModuleHandleA(PYTHON_DLL);
    for (int minor = 6; !python && minor < 40; minor++) {
        char dll[32];
        snprintf(dll, sizeof dll, "python3%d.dll", minor);
        python = GetModuleHandleA(dll);
    }
    return python ? library_symbol(python, name) : NULL;
#else
    return library_symbol(RTLD_DEFAULT, name);
#endif
}

/* The path of this binary. */
static int own_path(char *path, size_t size) {
#ifdef _WIN32
    HMODULE self = NULL;
    if (!GetModuleHandleExA(GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS | GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT,
                            (LPCSTR)(void *)&own_path, &self))
        return 1;
    DWORD n = GetModuleFileNameA(self, path, (DWORD)size);
    return n == 0 || n >= size;
#else
    Dl_info info;
    if (!dladdr((void *)&own_path, &info) || !info.dli_fname) return 1;
    snprintf(path, size, "%s", info.dli_fname);
    return 0;
#endif
}

static int is_executable(const char *path) {
#ifdef _WIN32
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
#else
    return access(path, X_OK) == 0;
#endif
}

/* Run `program -I -c code` and read its standard output (a pipe: CPython under wine cannot start
 * with a regular file as stdout) into out. 0 if it ran and exited 0. */
static int run_python(const char *program, const char *code, char *out, size_t size) {
    size_t got = 0;
    out[0] = '\0';
#ifdef _WIN32
    SECURITY_ATTRIBUTES inherit = {sizeof inherit, NULL, TRUE};
    HANDLE read_end, write_end, in_read, in_write;
    if (!CreatePipe(&read_end, &write_end, &inherit, 0)) return 1;
    if (!CreatePipe(&in_read, &in_write, &inherit, 0)) { CloseHandle(read_end); CloseHandle(write_end); return 1; }
    SetHandleInformation(read_end, HANDLE_FLAG_INHERIT, 0);
    SetHandleInformation(in_write, HANDLE_FLAG_INHERIT, 0);
    STARTUPINFOA start = {0};
    start.cb = sizeof start;
    start.dwFlags = STARTF_USESTDHANDLES;
    start.hStdInput = in_read;
    start.hStdOutput = write_end;
    start.hStdError = write_end;
    PROCESS_INFORMATION child;
    char command[PATH_SIZE + 1024];
    snprintf(command, sizeof command, "\"%s\" -I -c \"%s\"", program, code);   /* code has no '"' */
    BOOL started = CreateProcessA(program, command, NULL, NULL, TRUE, CREATE_NO_WINDOW, NULL, NULL, &start, &child);
    CloseHandle(write_end);
    CloseHandle(in_read);
    CloseHandle(in_write);
    if (!started) { CloseHandle(read_end); return 1; }
    DWORD r;
    while (got + 1 < size && ReadFile(read_end, out + got, (DWORD)(size - 1 - got), &r, NULL) && r > 0) got += r;
    out[got] = '\0';
    CloseHandle(read_end);
    WaitForSingleObject(child.hProcess, INFINITE);
    DWORD exit_code = 1;
    GetExitCodeProcess(child.hProcess, &exit_code);
    CloseHandle(child.hProcess);
    CloseHandle(child.hThread);
    return exit_code != 0;
#else
    int fd[2];
    if (pipe(fd) != 0) return 1;
    pid_t pid = fork();
    if (pid < 0) { close(fd[0]); close(fd[1]); return 1; }
    if (pid == 0) {
        dup2(fd[1], 1);
        close(fd[0]);
        close(fd[1]);
        execl(program, program, "-I", "-c", code, (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    ssize_t r;
    while (got + 1 < size && (r = read(fd[0], out + got, size - 1 - got)) > 0) got += (size_t)r;
    out[got] = '\0';
    close(fd[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    return !WIFEXITED(status) || WEXITSTATUS(status) != 0;
#endif
}

/* ------------------------------------------------------------------ FMI 2.0 types and signatures
 * The standard's headers (fmi2Functions.h with fmi2FunctionTypes.h and fmi2TypesPlatform.h, as
 * installed with fmpy; build.py adds their folder): every fmi2* definition below is checked by the
 * compiler against its declaration there. FMI2_FUNCTION_PREFIX stays unset, so the exports are
 * named fmi2Xxx, as a shared library's must be. */
#include "fmi2Functions.h"
#define EXPORT FMI2_Export

/* ------------------------------------------------------------------ instances */
typedef enum {
    INSTANTIATED = 1, INITIALIZATION = 2, STEPPING = 4, TERMINATED = 8, FAILED = 16
} mode;
static const char *MODE_NAMES[] = {"", "instantiated", "initialization mode", "", "step mode",
                                   "", "", "", "terminated", "", "", "", "", "", "", "", "error"};

#define INSTANCE_MAGIC 0x434d5052u  /* "CMPR": a pointer the host hands back is one of ours */
#define STATE_MAGIC 0x53544154u

typedef struct {
    uint32_t magic;
    char *name;
    char *resources;          /* the resources folder as a path */
    int visible;
    int logging_on;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    const core_api *core;
    void *slave;
    const core_variable *vars;
    size_t nvars;
    mode mode;
    double last_time;         /* the end of the last completed step (or the start time) */
    int discarded;            /* the last doStep was refused: fmi2Terminated reads true */
} instance;

typedef struct {
    uint32_t magic;
    mode mode;                /* the instance's mode and last successful time when the state was taken */
    double last_time;
    void *core_state;
} saved_state;

static void log_message(instance *c, fmi2Status status, const char *category, const char *message) {
    if (!c || !c->logger) return;
    if (status == fmi2OK && !c->logging_on) return;  /* warnings and errors always reach the host */
    c->logger(c->env, c->name, status, category, "%s", message);
}

static void log_error(instance *c, const char *format, ...) {
    char text[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    log_message(c, fmi2Error, "logStatusError", text);
}

static void core_log(void *env, int status, const char *category, const char *message) {
    log_message((instance *)env, (fmi2Status)status, category, message);
}

/* the core's result as the FMI status; an error leaves the instance unusable */
static fmi2Status map_status(instance *c, core_result result) {
    switch (result) {
    case CORE_OK: return fmi2OK;
    case CORE_WARNING: return fmi2Warning;
    case CORE_DISCARD: return fmi2Discard;
    default: c->mode = FAILED; return fmi2Error;
    }
}

/* the instance behind a component handle, if it is in one of the allowed modes */
static instance *checked(fmi2Component component, const char *function, int allowed) {
    instance *c = (instance *)component;
    if (!c || c->magic != INSTANCE_MAGIC) return NULL;
    if (!(c->mode & allowed)) {
        log_error(c, "%s is not allowed in %s", function, MODE_NAMES[c->mode]);
        return NULL;
    }
    if (!c->slave) {   /* a reset whose new model could not be opened */
        log_error(c, "%s: the instance has no model since a failed fmi2Reset; free it", function);
        return NULL;
    }
    return c;
}

static int null_arguments(instance *c, const char *function, size_t n, const void *vr, const void *values) {
    if (n > 0 && (!vr || !values)) {
        log_error(c, "%s: NULL value-reference or value array for %zu values", function, n);
        return 1;
    }
    return 0;
}

static const core_variable *find_variable(const instance *c, fmi2ValueReference vr) {
    size_t lo = 0, hi = c->nvars;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (c->vars[mid].vr == vr) return &c->vars[mid];
        if (c->vars[mid].vr < vr) lo = mid + 1; else hi = mid;
    }
    return NULL;
}

static const char *TYPE_NAMES[] = {"Real", "Integer", "Boolean", "String"};

/* every value reference known and of the function's type */
static int bad_references(instance *c, const char *function, int type, const fmi2ValueReference *vr, size_t n) {
    for (size_t i = 0; i < n; i++) {
        const core_variable *v = find_variable(c, vr[i]);
        if (!v) { log_error(c, "%s: unknown value reference %u", function, vr[i]); return 1; }
        if (v->type != type) {
            log_error(c, "%s: value reference %u is a %s variable, not %s", function, vr[i],
                      TYPE_NAMES[v->type], TYPE_NAMES[type]);
            return 1;
        }
    }
    return 0;
}

/* what may be set in the instance's mode: parameters before the end of initialisation, tunable
 * parameters and inputs later; outputs, calculated parameters and the independent variable never */
static int not_settable(instance *c, const char *function, const fmi2ValueReference *vr, size_t n) {
    for (size_t i = 0; i < n; i++) {
        const core_variable *v = find_variable(c, vr[i]);
        int ok;
        if (v->causality == CAUSALITY_INPUT) ok = 1;
        else if (v->causality == CAUSALITY_PARAMETER && v->variability != VARIABILITY_CONSTANT)
            ok = v->variability == VARIABILITY_TUNABLE || (c->mode & (INSTANTIATED | INITIALIZATION));
        else ok = 0;
        if (!ok) {
            const char *what = v->causality == CAUSALITY_PARAMETER ? "a fixed parameter" :
                               v->causality == CAUSALITY_OUTPUT ? "an output" : "not settable";
            log_error(c, "%s: value reference %u is %s and cannot be set in %s", function, vr[i], what,
                      MODE_NAMES[c->mode]);
            return 1;
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ resource location */
static int hex_value(char ch) {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* The path of a resource location: file:///abs, file:/abs, file://localhost/abs (percent-encoded
 * or not), or a plain absolute path; it must name an existing folder. 0, or 1 with the reason. */
static int resource_path(const char *uri, char *path, size_t size, char *why, size_t why_size) {
    const char *p = uri;
    if (!uri) { snprintf(why, why_size, "no resource location given"); return 1; }
    if (strncmp(p, "file:", 5) == 0) {
        p += 5;
        if (strncmp(p, "//", 2) == 0) {          /* an authority: empty or localhost only */
            p += 2;
            if (strncmp(p, "localhost/", 10) == 0) p += 9;
            else if (*p != '/') {
                snprintf(why, why_size, "resource location %s names a remote host; only local files are supported", uri);
                return 1;
            }
        }
    }
#ifdef _WIN32
    /* file:///C:/dir gives /C:/dir here; a plain path may be C:\dir */
    if (p[0] == '/' && ((p[1] >= 'A' && p[1] <= 'Z') || (p[1] >= 'a' && p[1] <= 'z')) && p[2] == ':') p++;
    if (!(((p[0] >= 'A' && p[0] <= 'Z') || (p[0] >= 'a' && p[0] <= 'z')) && p[1] == ':' && (p[2] == '/' || p[2] == '\\'))) {
        snprintf(why, why_size, "resource location %s is not an absolute file URI with a drive letter", uri);
        return 1;
    }
    const size_t root = 3;   /* C:/ */
#else
    if (*p != '/') { snprintf(why, why_size, "resource location %s is not an absolute file URI", uri); return 1; }
    const size_t root = 1;
#endif
    size_t k = 0;
    for (; *p && k + 1 < size; p++) {
        if (*p == '%') {
            int hi = hex_value(p[1]), lo = hi < 0 ? -1 : hex_value(p[2]);
            if (lo < 0) { snprintf(why, why_size, "resource location %s has a bad percent-escape", uri); return 1; }
            path[k++] = (char)(hi * 16 + lo);
            p += 2;
        } else path[k++] = *p;
    }
    if (*p) { snprintf(why, why_size, "resource location %s is too long", uri); return 1; }
    while (k > root && (path[k - 1] == '/' || path[k - 1] == '\\')) k--;
    path[k] = '\0';
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(why, why_size, "resource location %s is not an existing folder (%s)", uri, path);
        return 1;
    }
    return 0;
}

/* ------------------------------------------------------------------ the Python runtime (process-wide) */
static const core_api *runtime_core = NULL;   /* this binary's core, once a runtime runs */

static int is_file(const char *path) {
    struct stat st;
    return path && *path && stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Ask the Python executable `program` for its major.minor version and its shared libpython. */
static int query_python(const char *program, char *version, size_t vsize, char *library_path, size_t lsize) {
#ifdef _WIN32   /* python3XY.dll is in the base installation's folder (a virtual environment's too) */
    static const char *code = "import os, sys; print('%d.%d' % sys.version_info[:2]); "
        "print(os.path.join(sys.base_prefix, 'python%d%d.dll' % sys.version_info[:2]))";
#else
    static const char *code =
        "import os, sys, sysconfig\n"
        "print('%d.%d' % sys.version_info[:2])\n"
        "print(os.path.join(sysconfig.get_config_var('LIBDIR') or '', sysconfig.get_config_var('INSTSONAME') or ''))\n";
#endif
    char out[PATH_SIZE + 64];
    if (run_python(program, code, out, sizeof out)) return 1;
    char *line2 = strchr(out, '\n');
    if (!line2) return 1;
    *line2++ = '\0';
    line2[strcspn(line2, "\r\n")] = '\0';
    out[strcspn(out, "\r")] = '\0';
    snprintf(version, vsize, "%s", out);
    snprintf(library_path, lsize, "%s", line2);
    return 0;
}

/* The first python3.X (this build's version) or python3 on PATH (Windows: python.exe). */
static int python_on_path(char *found, size_t size) {
    const char *path = getenv("PATH");
    if (!path) return 1;
    for (int n = 0; PYTHON_NAMES[n]; n++) {
        const char *p = path;
        while (*p) {
            const char *sep = strchr(p, PATH_LIST_SEPARATOR);
            size_t len = sep ? (size_t)(sep - p) : strlen(p);
            snprintf(found, size, "%.*s/%s", (int)len, p, PYTHON_NAMES[n]);
            if (len && is_executable(found)) return 0;
            p += len + (sep ? 1 : 0);
        }
    }
    return 1;
}

/* The directory of this binary, for the core beside it. */
static int own_directory(char *dir, size_t size) {
    if (own_path(dir, size)) return 1;
    char *slash = strrchr(dir, '/');
#ifdef _WIN32
    char *backslash = strrchr(dir, '\\');
    if (backslash > slash) slash = backslash;
#endif
    if (!slash) return 1;
    *slash = '\0';
    return 0;
}

static const core_api *open_core(char *why, size_t why_size) {
    char dir[PATH_SIZE], file[PATH_SIZE + 64], error[512];
    if (own_directory(dir, sizeof dir)) { snprintf(why, why_size, "cannot locate the FMU's binary folder"); return NULL; }
    snprintf(file, sizeof file, "%s/%s", dir, CORE_FILE);
    library lib = open_library(file, 0);
    if (!lib) {
        snprintf(why, why_size, "cannot load the FMU's Python core %s: %s", file, library_error(error, sizeof error));
        return NULL;
    }
    core_api_function get = (core_api_function)library_symbol(lib, CORE_API_SYMBOL);
    const core_api *api = get ? get() : NULL;
    if (!api || api->version != CORE_API_VERSION) {
        snprintf(why, why_size, "%s is not this FMU's Python core (interface version)", file);
        return NULL;   /* left loaded: unloading a library that touched Python is not safe */
    }
    return api;
}

#define HOW_TO_POINT "set COMPRESSOR_FMU_PYTHON to a Python " PYTHON_VERSION \
    " executable (shared libpython, with numpy installed) before starting the host, or use an FMU " \
    "built with --self-contained"

/* The core with a running Python runtime: the process's own, or one this binary starts (the one
 * the FMU with resources folder `resources` carries, if it carries one). */
static const core_api *runtime(const char *resources, char *why, size_t why_size) {
    lock_runtime();
    const core_api *core = runtime_core;
    if (core) { unlock_runtime(); return core; }
    int (*is_initialized)(void) = (int (*)(void))python_symbol("Py_IsInitialized");
    if (is_initialized && is_initialized()) {          /* a Python host: use its interpreter */
        const char *(*get_version)(void) = (const char *(*)(void))python_symbol("Py_GetVersion");
        const char *running = get_version ? get_version() : "?";
        size_t len = strlen(PYTHON_VERSION);
        if (strncmp(running, PYTHON_VERSION, len) != 0 || (running[len] != '.' && running[len] != ' ')) {
            snprintf(why, why_size, "this process already runs Python %.20s, but this FMU is built for Python %s: "
                     "one process cannot hold two Python versions; run the FMU in a host process without "
                     "Python or with Python %s, or rebuild the FMU with this process's Python",
                     running, PYTHON_VERSION, PYTHON_VERSION);
            unlock_runtime();
            return NULL;
        }
        core = open_core(why, why_size);
    } else {                                           /* a C host: load and start a Python */
        char program[PATH_SIZE], version[64] = "", library_path[PATH_SIZE] = "", error[512];
        const char *chosen = getenv("COMPRESSOR_FMU_PYTHON");
        char carried[PATH_SIZE];
        snprintf(carried, sizeof carried, "%s/python/" PLATFORM_NAME "/" CARRIED_LIBRARY, resources);
        if (is_file(carried)) {      /* a self-contained FMU: the runtime it carries, first */
            snprintf(program, sizeof program, "%s/python/" PLATFORM_NAME "/" CARRIED_PROGRAM, resources);
            snprintf(version, sizeof version, "%s", PYTHON_VERSION);
            snprintf(library_path, sizeof library_path, "%s", carried);
        } else if (chosen && *chosen) {
            snprintf(program, sizeof program, "%s", chosen);
            if (query_python(program, version, sizeof version, library_path, sizeof library_path)) {
                snprintf(why, why_size, "COMPRESSOR_FMU_PYTHON=%s does not run as a Python interpreter; %s",
                         chosen, HOW_TO_POINT);
                goto fail;
            }
        } else if (is_file(PYTHON_EXECUTABLE) && is_file(PYTHON_LIBRARY)) {
            snprintf(program, sizeof program, "%s", PYTHON_EXECUTABLE);
            snprintf(version, sizeof version, "%s", PYTHON_VERSION);
            snprintf(library_path, sizeof library_path, "%s", PYTHON_LIBRARY);
        } else if (python_on_path(program, sizeof program) == 0) {
            if (query_python(program, version, sizeof version, library_path, sizeof library_path)) {
                snprintf(why, why_size, "the Python this FMU was built with (%s) is not on this machine, and %s "
                         "does not run; %s", PYTHON_EXECUTABLE, program, HOW_TO_POINT);
                goto fail;
            }
        } else {
#ifdef _WIN32
            snprintf(why, why_size, "no Python %s found: this FMU carries none (built without --self-contained) "
                     "and no python.exe is on PATH; %s", PYTHON_VERSION, HOW_TO_POINT);
#else
            snprintf(why, why_size, "the Python this FMU was built with (%s, libpython %s) is not on this machine "
                     "and no python%s or python3 is on PATH; %s", PYTHON_EXECUTABLE, PYTHON_LIBRARY,
                     PYTHON_VERSION, HOW_TO_POINT);
#endif
            goto fail;
        }
        if (strcmp(version, PYTHON_VERSION) != 0) {
            snprintf(why, why_size, "%s is Python %s, but this FMU is built for Python %s; %s", program, version,
                     PYTHON_VERSION, HOW_TO_POINT);
            goto fail;
        }
        if (!is_file(library_path)) {
            snprintf(why, why_size, "%s (Python %s) has no shared libpython (%s): it cannot be embedded; %s",
                     program, version, library_path, HOW_TO_POINT);
            goto fail;
        }
        if (!open_library(library_path, 1)) {  /* global: numpy's extensions need its symbols */
            snprintf(why, why_size, "cannot load %s: %s; %s", library_path, library_error(error, sizeof error),
                     HOW_TO_POINT);
            goto fail;
        }
        core = open_core(why, why_size);
        if (core && core->start(program, why, why_size)) core = NULL;
    }
    runtime_core = core;
fail:
    unlock_runtime();
    return runtime_core;
}

/* ------------------------------------------------------------------ inquiry */
EXPORT const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
EXPORT const char *fmi2GetVersion(void) { return fmi2Version; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn, size_t nCategories,
                                      const fmi2String categories[]) {
    instance *c = checked(component, "fmi2SetDebugLogging", INSTANTIATED | INITIALIZATION | STEPPING | TERMINATED | FAILED);
    if (!c) return fmi2Error;
    if (nCategories > 0 && !categories) { log_error(c, "fmi2SetDebugLogging: NULL category array"); return fmi2Error; }
    c->logging_on = loggingOn != fmi2False;
    return fmi2OK;
}

/* ------------------------------------------------------------------ creation and destruction */
static void release(instance *c) {
    if (c->slave) c->core->free_slave(c->slave);
    c->slave = NULL;
    c->magic = 0;
    free(c->name);
    free(c->resources);
    free(c);
}

static int open_slave(instance *c) {
    c->slave = c->core->instantiate(c->resources, c->name, c->visible, core_log, c);
    if (!c->slave) return 1;
    if (c->core->variables(c->slave, &c->vars, &c->nvars)) {
        log_error(c, "the FMU's model has no readable variable table");
        return 1;
    }
    c->mode = INSTANTIATED;
    return 0;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (!functions || !functions->logger) return NULL;   /* nobody to tell */
    instance probe = {.magic = INSTANCE_MAGIC, .name = (char *)(instanceName ? instanceName : "?"),
                      .logger = functions->logger, .env = functions->componentEnvironment, .mode = INSTANTIATED};
    char path[PATH_SIZE], why[4096];
    if (!instanceName || !*instanceName) { log_error(&probe, "fmi2Instantiate: no instance name"); return NULL; }
    if (fmuType != fmi2CoSimulation) {
        log_error(&probe, "fmi2Instantiate: this FMU supports co-simulation only, not model exchange");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, FMU_GUID) != 0) {
        log_error(&probe, "fmi2Instantiate: GUID %s does not match this FMU's %s (modelDescription.xml of another build?)",
                  fmuGUID ? fmuGUID : "(null)", FMU_GUID);
        return NULL;
    }
    if (resource_path(fmuResourceLocation, path, sizeof path, why, sizeof why)) {
        log_error(&probe, "fmi2Instantiate: %s", why);
        return NULL;
    }
    const core_api *core = runtime(path, why, sizeof why);
    if (!core) { log_error(&probe, "fmi2Instantiate: %s", why); return NULL; }
    instance *c = calloc(1, sizeof *c);
    if (!c) { log_error(&probe, "fmi2Instantiate: out of memory"); return NULL; }
    c->magic = INSTANCE_MAGIC;
    c->name = strdup(instanceName);
    c->resources = strdup(path);
    c->visible = visible != fmi2False;
    c->logging_on = loggingOn != fmi2False;
    c->logger = functions->logger;
    c->env = functions->componentEnvironment;
    c->core = core;
    if (!c->name || !c->resources || open_slave(c)) {
        release(c);
        return NULL;
    }
    return c;
}

EXPORT void fmi2FreeInstance(fmi2Component component) {
    instance *c = (instance *)component;
    if (!c || c->magic != INSTANCE_MAGIC) return;
    release(c);
}

EXPORT fmi2Status fmi2Reset(fmi2Component component) {
    instance *c = checked(component, "fmi2Reset", INSTANTIATED | INITIALIZATION | STEPPING | TERMINATED | FAILED);
    if (!c) return fmi2Error;
    c->core->free_slave(c->slave);
    c->slave = NULL;
    c->vars = NULL;
    c->nvars = 0;
    c->mode = FAILED;
    c->last_time = 0.0;
    c->discarded = 0;
    return open_slave(c) ? fmi2Error : fmi2OK;
}

/* ------------------------------------------------------------------ initialisation, stepping, end */
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                      fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    instance *c = checked(component, "fmi2SetupExperiment", INSTANTIATED);
    if (!c) return fmi2Error;
    c->last_time = startTime;
    return map_status(c, c->core->setup(c->slave, startTime, stopTimeDefined != fmi2False, stopTime,
                                        toleranceDefined != fmi2False, tolerance));
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    instance *c = checked(component, "fmi2EnterInitializationMode", INSTANTIATED);
    if (!c) return fmi2Error;
    fmi2Status status = map_status(c, c->core->enter_initialization(c->slave));
    if (status <= fmi2Warning) c->mode = INITIALIZATION;
    return status;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    instance *c = checked(component, "fmi2ExitInitializationMode", INITIALIZATION);
    if (!c) return fmi2Error;
    core_result result = c->core->exit_initialization(c->slave);
    if (result == CORE_DISCARD) result = CORE_ERROR;   /* an initialisation cannot be retried */
    fmi2Status status = map_status(c, result);
    if (status <= fmi2Warning) c->mode = STEPPING;
    return status;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                             fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    (void)noSetFMUStatePriorToCurrentPoint;
    instance *c = checked(component, "fmi2DoStep", STEPPING);
    if (!c) return fmi2Error;
    fmi2Status status = map_status(c, c->core->do_step(c->slave, currentCommunicationPoint, communicationStepSize));
    c->discarded = status == fmi2Discard;
    if (status <= fmi2Warning) c->last_time = currentCommunicationPoint + communicationStepSize;
    return status;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component component) {
    instance *c = checked(component, "fmi2CancelStep", STEPPING);
    if (!c) return fmi2Error;
    log_error(c, "fmi2CancelStep: doStep is never asynchronous here, there is no step to cancel");
    return fmi2Error;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component component) {
    instance *c = checked(component, "fmi2Terminate", STEPPING | FAILED);
    if (!c) return fmi2Error;
    if (c->mode == FAILED) return fmi2OK;   /* nothing to finish: the failure was reported */
    fmi2Status status = map_status(c, c->core->terminate(c->slave));
    if (status <= fmi2Warning) c->mode = TERMINATED;
    return status;
}

/* ------------------------------------------------------------------ values */
#define READABLE (INSTANTIATED | INITIALIZATION | STEPPING | TERMINATED | FAILED)
#define WRITABLE (INSTANTIATED | INITIALIZATION | STEPPING)

static fmi2Status get_values(fmi2Component component, const char *function, int type,
                             const fmi2ValueReference vr[], size_t nvr, void *values) {
    instance *c = checked(component, function, READABLE);
    if (!c || null_arguments(c, function, nvr, vr, values) || bad_references(c, function, type, vr, nvr))
        return fmi2Error;
    if (nvr == 0) return fmi2OK;
    core_result result = c->core->get(c->slave, type, vr, nvr, values);
    if (result == CORE_ERROR) { log_error(c, "%s failed", function); return fmi2Error; }  /* instance intact */
    return map_status(c, result);
}

static fmi2Status set_values(fmi2Component component, const char *function, int type,
                             const fmi2ValueReference vr[], size_t nvr, const void *values) {
    instance *c = checked(component, function, WRITABLE);
    if (!c || null_arguments(c, function, nvr, vr, values) || bad_references(c, function, type, vr, nvr)
        || not_settable(c, function, vr, nvr))
        return fmi2Error;
    if (nvr == 0) return fmi2OK;
    core_result result = c->core->set(c->slave, type, vr, nvr, values);
    if (result == CORE_ERROR) return fmi2Error;   /* a refused value: logged, the instance intact */
    return map_status(c, result);
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    return get_values(c, "fmi2GetReal", CORE_REAL, vr, nvr, value);
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    return get_values(c, "fmi2GetInteger", CORE_INTEGER, vr, nvr, value);
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    return get_values(c, "fmi2GetBoolean", CORE_BOOLEAN, vr, nvr, value);
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    return get_values(c, "fmi2GetString", CORE_STRING, vr, nvr, (void *)value);
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    return set_values(c, "fmi2SetReal", CORE_REAL, vr, nvr, value);
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    return set_values(c, "fmi2SetInteger", CORE_INTEGER, vr, nvr, value);
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    return set_values(c, "fmi2SetBoolean", CORE_BOOLEAN, vr, nvr, value);
}
EXPORT fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[]) {
    instance *c = checked(component, "fmi2SetString", WRITABLE);
    if (!c) return fmi2Error;
    if (value) for (size_t i = 0; i < nvr; i++) if (!value[i]) {
        log_error(c, "fmi2SetString: NULL string for value reference %u", vr ? vr[i] : 0u);
        return fmi2Error;
    }
    return set_values(component, "fmi2SetString", CORE_STRING, vr, nvr, (const void *)value);
}

/* ------------------------------------------------------------------ state */
#define STATEFUL (INSTANTIATED | INITIALIZATION | STEPPING | TERMINATED)

static saved_state *checked_state(instance *c, const char *function, fmi2FMUstate state) {
    saved_state *s = (saved_state *)state;
    if (!s || s->magic != STATE_MAGIC) { log_error(c, "%s: not an FMU state of this FMU", function); return NULL; }
    return s;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    instance *c = checked(component, "fmi2GetFMUstate", STATEFUL);
    if (!c) return fmi2Error;
    if (!FMUstate) { log_error(c, "fmi2GetFMUstate: NULL state pointer"); return fmi2Error; }
    saved_state *s = (*FMUstate && ((saved_state *)*FMUstate)->magic == STATE_MAGIC) ? *FMUstate : NULL;
    void *taken = NULL;
    core_result result = c->core->get_state(c->slave, &taken);
    if (result >= CORE_DISCARD) { log_error(c, "fmi2GetFMUstate failed"); return fmi2Error; }
    if (!s) {   /* a new state; an existing one given back is overwritten (the standard's reuse) */
        s = calloc(1, sizeof *s);
        if (!s) { c->core->free_state(taken); log_error(c, "fmi2GetFMUstate: out of memory"); return fmi2Error; }
        s->magic = STATE_MAGIC;
    } else {
        c->core->free_state(s->core_state);
    }
    s->mode = c->mode;
    s->last_time = c->last_time;
    s->core_state = taken;
    *FMUstate = s;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate FMUstate) {
    instance *c = checked(component, "fmi2SetFMUstate", STATEFUL | FAILED);
    if (!c) return fmi2Error;
    saved_state *s = checked_state(c, "fmi2SetFMUstate", FMUstate);
    if (!s) return fmi2Error;
    core_result result = c->core->set_state(c->slave, s->core_state);
    if (result >= CORE_DISCARD) return fmi2Error;   /* refused: logged, the current state stays */
    c->mode = s->mode;
    c->last_time = s->last_time;
    c->discarded = 0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *FMUstate) {
    instance *c = checked(component, "fmi2FreeFMUstate", STATEFUL | FAILED);
    if (!c) return fmi2Error;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    saved_state *s = checked_state(c, "fmi2FreeFMUstate", *FMUstate);
    if (!s) return fmi2Error;
    c->core->free_state(s->core_state);
    s->magic = 0;
    free(s);
    *FMUstate = NULL;
    return fmi2OK;
}

/* serialized: a header (magic, mode, last successful time) then the core's bytes */
typedef struct { uint32_t magic; uint32_t mode; double last_time; } serial_header;

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate FMUstate, size_t *size) {
    instance *c = checked(component, "fmi2SerializedFMUstateSize", STATEFUL | FAILED);
    if (!c) return fmi2Error;
    saved_state *s = checked_state(c, "fmi2SerializedFMUstateSize", FMUstate);
    const char *bytes;
    size_t n;
    if (!s) return fmi2Error;
    if (!size) { log_error(c, "fmi2SerializedFMUstateSize: NULL size pointer"); return fmi2Error; }
    if (c->core->serialize(c->slave, s->core_state, &bytes, &n) >= CORE_DISCARD) return fmi2Error;
    *size = sizeof(serial_header) + n;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                        size_t size) {
    instance *c = checked(component, "fmi2SerializeFMUstate", STATEFUL | FAILED);
    if (!c) return fmi2Error;
    saved_state *s = checked_state(c, "fmi2SerializeFMUstate", FMUstate);
    const char *bytes;
    size_t n;
    if (!s) return fmi2Error;
    if (!serializedState) { log_error(c, "fmi2SerializeFMUstate: NULL buffer"); return fmi2Error; }
    if (c->core->serialize(c->slave, s->core_state, &bytes, &n) >= CORE_DISCARD) return fmi2Error;
    if (size < sizeof(serial_header) + n) {
        log_error(c, "fmi2SerializeFMUstate: buffer of %zu bytes, the state needs %zu", size, sizeof(serial_header) + n);
        return fmi2Error;
    }
    serial_header header = {STATE_MAGIC, (uint32_t)s->mode, s->last_time};
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, bytes, n);
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[], size_t size,
                                          fmi2FMUstate *FMUstate) {
    instance *c = checked(component, "fmi2DeSerializeFMUstate", STATEFUL | FAILED);
    if (!c) return fmi2Error;
    serial_header header;
    if (!serializedState || !FMUstate || size < sizeof header) {
        log_error(c, "fmi2DeSerializeFMUstate: no state bytes (%zu bytes)", size);
        return fmi2Error;
    }
    memcpy(&header, serializedState, sizeof header);
    if (header.magic != STATE_MAGIC || !(header.mode & STATEFUL) || (header.mode & (header.mode - 1))) {
        log_error(c, "fmi2DeSerializeFMUstate: these %zu bytes are not a serialized state of this FMU", size);
        return fmi2Error;
    }
    void *taken = NULL;
    if (c->core->deserialize(c->slave, serializedState + sizeof header, size - sizeof header, &taken) >= CORE_DISCARD)
        return fmi2Error;
    saved_state *s = calloc(1, sizeof *s);
    if (!s) { c->core->free_state(taken); log_error(c, "fmi2DeSerializeFMUstate: out of memory"); return fmi2Error; }
    s->magic = STATE_MAGIC;
    s->mode = (mode)header.mode;
    s->last_time = header.last_time;
    s->core_state = taken;
    *FMUstate = s;
    return fmi2OK;
}

/* ------------------------------------------------------------------ not provided (capability flags false) */
static fmi2Status unsupported(fmi2Component component, const char *function) {
    instance *c = (instance *)component;
    if (c && c->magic == INSTANCE_MAGIC) log_error(c, "%s is not provided by this FMU (see its capability flags)", function);
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                               fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                              const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                               const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
/* doStep is synchronous: of the status kinds, a master may ask after a Discard for the last
 * successful time and whether the slave wants to stop (it does: the step cannot be done as asked;
 * a master that retries from a saved state with a smaller step or other inputs still may); any
 * other kind cannot be given, which the standard answers with fmi2Discard */
static fmi2Status no_status(fmi2Component component, const char *function) {
    instance *c = checked(component, function, STEPPING | TERMINATED | FAILED);
    if (!c) return fmi2Error;
    log_message(c, fmi2Discard, "logStatusDiscard", "this status kind is not provided (doStep is synchronous)");
    return fmi2Discard;
}

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime || !value) return no_status(component, "fmi2GetRealStatus");
    instance *c = checked(component, "fmi2GetRealStatus", STEPPING | TERMINATED | FAILED);
    if (!c) return fmi2Error;
    *value = c->last_time;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s, fmi2Boolean *value) {
    if (s != fmi2Terminated || !value) return no_status(component, "fmi2GetBooleanStatus");
    instance *c = checked(component, "fmi2GetBooleanStatus", STEPPING | TERMINATED | FAILED);
    if (!c) return fmi2Error;
    *value = (c->discarded || c->mode != STEPPING) ? fmi2True : fmi2False;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}
