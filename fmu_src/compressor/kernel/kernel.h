/* kernel.h: the types and small helpers every part of the compiled kernel shares.
 *
 * The kernel is the compressor model's native engine: the same equations and algorithm as the
 * Python modules (the reference; tests/test_native.py compares the two), so that a whole advance
 * runs without a Python call per step. One part per Python module: film_integrals.c, film_short.c,
 * film_long.c, film_finite.c, contact.c and films.c (bearings.py, films/, film_tables.py,
 * asperity.py), loads.c (loads.py), refrigerants.c, ideal_gas.c, valves.c and cylinder.c
 * (refrigerants.py, ideal_gas.py, valves.py, cylinder.py: the real-gas cylinder),
 * mechanism.c (mechanism.py), system.c (system.py: the global matrix system, paper eq. 13),
 * integrator.c (integrator.py: Newmark predictor-corrector with step rejection), api.c (the
 * exported cf_* functions native.py calls). newmark_kernel.c includes them in that order: one
 * translation unit. SI units throughout; every constant comes from the caller (native.py builds the
 * configuration from a parameter set), laid out as contract.h (generated from kernel_contract.py)
 * says.
 *
 * Unknown order inside the kernel (z): the ndof shaft accelerations q'' first, then the 12
 * mechanism unknowns; equation order: the ndof shaft equations, then the 12 mechanism rows. With
 * the shaft numbered node by node, the matrix is banded apart from the crank-node and mechanism
 * rows and columns, and the LU (system.c, solve) works on that structure. The state buffer
 * exchanged with Python holds z in system.py's order (mechanism unknowns first).
 *
 * Where the arithmetic differs from numpy's on purpose: the shaft forces are summed over the motion
 * off the journals' rigid line (equations) and the LU pivots on scaled rows (solve); both are more
 * accurate, see there.
 */
#ifndef KERNEL_H
#define KERNEL_H
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contract.h"   /* generated from kernel_contract.py into the build folder by native.build_kernel */

#define TWO_PI 6.283185307179586
#define PI 3.141592653589793
#define MECHANISM_UNKNOWNS 12   /* mechanism.N_UNKNOWNS */
#define THETA_UNKNOWN 9         /* theta'' among the mechanism unknowns */
#define TORQUE_ROW 11           /* the crank's torque balance among the mechanism rows */

/* impedance table of the finite bearing (film_tables.FilmTable): values[(iu * (n_alpha + PAD) + ia) * NQ + q],
 * padded by one node before and two after on both axes; owned by Python */
#define TABLE_PAD 3
#define TABLE_NQ 5    /* (1 - eps)^2 f_r, (1 - eps)^2 f_t, (1 - eps)^2 g, cos phi_p, sin phi_p */
typedef struct {
    const double *values;
    int n_u, n_alpha;
    double du, dalpha;
} Table;

/* the Greenwood-Tripp table (asperity.py, kernel_contract.CONTACT_TABLE): ln F_5/2 and its slope at
 * t_low + k t_step, the Gauss-Legendre nodes and weights on [0, 1] of the contact arc; owned by Python */
typedef struct {
    int count, points;
    double t_low, t_step, t_high, at_high;   /* at_high: F_5/2(t_high), the node there */
    const double *nodes, *weights, *log_value, *log_slope;
} ContactTable;

/* a refrigerant's table (refrigerants.RefrigerantTable, kernel_contract.GAS_TABLE): at the padded
 * node (k, j) of xi = ln rho and x the quantities values[(k * (n_x + pad) + j) * GAS_QUANTITIES + q]
 * (contract.h's GAS_QUANTITY_*), u_g[k] and u_top[k]; owned by Python (cf_set_gas_table) */
typedef struct {
    int n_rho, n_x, pad;
    double xi_min, dxi, x_tol, xi_tol;
    const double *values, *u_g, *u_top;
} GasTable;

/* the cylinder gas's properties at a state (refrigerants.GasState, the values the kernel uses) */
typedef struct {
    double p, T, h, c, mu, conductivity;
} GasState;

/* the asperity contact of a journal position (asperity.ContactState) */
typedef struct {
    double force, stiffness, normal, normal_slope, area, area_slope, pressure_max, film_parameter;
} Contact;

/* the last contact a bearing computed and its eccentricity ratio (a step's equations, tangents and
 * bookkeeping ask for the same position several times); valid = 0: none yet */
typedef struct {
    double eps;
    Contact contact;
    int valid;
} ContactCache;

/* The structs whose members are declared in kernel_contract.py (contract.h's *_FIELDS lists):
 * each member, and its unpacking from (or packing into) its record, comes from that list, so no
 * member is written or read by hand. */
#define MEMBER(type, name, index) type name;
#define ARRAY_MEMBER(type, name, index, count) type name[count];
#define UNPACK(type, name, index) out->name = (type)values[index];
#define UNPACK_ARRAY(type, name, index, count) \
    for (int i_ = 0; i_ < (count); i_++) out->name[i_] = (type)values[(index) + i_];
#define PACK(type, name, index) values[index] = in->name;
#define UNSET(type, name, index) out->name = NAN;
#define NO_ARRAYS(type, name, index, count)

/* the kernel's configuration (kernel_contract.CONFIG), unpacked once in cf_new */
typedef struct { CONFIG_FIELDS(MEMBER, ARRAY_MEMBER) } Config;
static void config_from(const double *values, Config *out) { CONFIG_FIELDS(UNPACK, UNPACK_ARRAY) }

/* a journal's film values (declarations.FilmValues, kernel_contract.FILM) */
typedef struct { FILM_FIELDS(MEMBER, ARRAY_MEMBER) } FilmValues;
static void film_values_to(const FilmValues *in, double *values) { FILM_FIELDS(PACK, NO_ARRAYS) }
/* every member NaN: what a computation leaves unwritten shows as NaN (native.py refuses a kernel
 * whose outputs have one, naming it) */
static void film_values_unset(FilmValues *out) { FILM_FIELDS(UNSET, NO_ARRAYS) }

/* one reed valve (valves.ReedValve, kernel_contract.VALVE) */
typedef struct { VALVE_FIELDS(MEMBER, ARRAY_MEMBER) } Valve;
static void valve_from(const double *values, Valve *out) { VALVE_FIELDS(UNPACK, UNPACK_ARRAY) }

/* the real-gas cylinder's gas at an instant (declarations.CylinderGas, kernel_contract.CYLINDER) */
typedef struct { CYLINDER_FIELDS(MEMBER, ARRAY_MEMBER) } CylinderGas;
static void cylinder_gas_from(const double *values, CylinderGas *out) { CYLINDER_FIELDS(UNPACK, UNPACK_ARRAY) }
static void cylinder_gas_to(const CylinderGas *in, double *values) { CYLINDER_FIELDS(PACK, NO_ARRAYS) }

/* one journal bearing (bearings.JournalBearing): its block of the configuration (kernel_contract.BEARING:
 * geometry (m), viscosity (Pa s), its asperity contact, surface_roughness 0: none, the codes of its theory
 * and region), and what the kernel gives it: the finite theory's table, the Greenwood-Tripp table and
 * the kernel's contact cache (or NULL) */
typedef struct {
    BEARING_FIELDS(MEMBER, ARRAY_MEMBER)
    Table table;             /* THEORY_FINITE only */
    const ContactTable *contact_table;
    ContactCache *cache;
} Bearing;

/* a journal state in the film's polar frame (bearings.py): eccentricity ratio, the film's (at most
 * eccentricity_limit), the attitude's cosine and sine and the squeeze / whirl velocities W_r, W_t */
typedef struct {
    double eps, eps_film, cr, sr, wr, wt;
} Polar;

/* what stopped a call: kind (FAILURE_*, 0 for none), the bearing (0 upper, 1 lower), its
 * eccentricity ratio, film parameter, contact pressure and seizure limit (Pa), the corrector's last
 * scaled change, the cylinder gas's density (kg/m^3) and internal energy (J/kg) outside its table */
typedef struct {
    int kind, bearing;
    double eps, film_parameter, pressure, limit, change, gas_density, gas_energy;
} Failure;

#define TAN_K(b) (TAN_UPPER_K + (TAN_LOWER_K - TAN_UPPER_K) * (b))   /* bearing b's K, C in the tangent data */
#define TAN_C(b) (TAN_UPPER_C + (TAN_LOWER_C - TAN_UPPER_C) * (b))
#define TAN_FRICTION_XY(b) (TAN_UPPER_FRICTION_XY + (TAN_LOWER_FRICTION_XY - TAN_UPPER_FRICTION_XY) * (b))

/* the kernel set up for one model (cf_new): its configuration, bearings, shaft matrices, the
 * system's structure and work arrays */
typedef struct {
    int ndof, n, nz;   /* shaft DOFs (cfg.ndof); Newmark DOFs X = (theta, q), 1 + ndof; unknowns z, ndof + 12 */
    Config cfg;
    Bearing bearings[2];                  /* upper, lower */
    ContactCache contact_cache[2];        /* theirs */
    double *mass, *stiffness, *damping, *gyroscopic;   /* ndof x ndof, row-major */
    double *rigid;                        /* ndof x 4 each: the rigid lines of unit upper x, lower x, upper y,
                                           * lower y journal motion, then K and D times them (row-major) */
    double *off_line;                     /* 2 ndof: positions and velocities less their rigid line (equations) */
    int *band_lo, *band_hi;               /* nonzero column range of each shaft row (union) */
    double *scale;                        /* n */
    double *base;                         /* nz x nz: shaft mass block, built once */
    double *a, *rhs, *z, *work;           /* nz x nz, nz, nz, 8 n + 3 nz */
    double *res_a, *res_rhs;              /* nz x nz, nz: an iterate's assembly beside the LU in a (residual) */
    int *pivot, *op_start, *op_row;       /* the last LU's row swaps (nz) and eliminations (op_start: nz + 1, */
    double *op_factor;                    /*   op_row, op_factor: nz x nz), replayed on a new right-hand side */
    double *next;                         /* the state buffer of a step being tried */
    int *row_end, *row_start0, *row_end0, *row_limit;   /* LU work; structure of the system: row_start0 and
                                                          * row_limit twice, without and with the torque row's
                                                          * coupling to the journals (coupled) */
    int coupled;                          /* the matrix holds the asperity friction's chord (add_chord) */
    int factored;                         /* a holds a completed LU: row i nonzero in [i, row_end[i]) only */
    int assembled;                        /* a holds the base and one assembly's own entries only (res_a always) */
    int *copy_start;                      /* per row: the first column the assembly writes (either structure) */
    double inputs[IN_SIZE];
    ContactTable contact_table;
    Failure fail;
    /* the real-gas cylinder: its table (ideal gas: none), reeds, the end of the step being tried (a
     * step's equations solve the gas to it), the step's last solve (the gas the step ends with), and
     * the last solve's start and end (the next solve's first iterate: cylinder.RealGasCylinder._guess) */
    GasTable gas_table;
    Valve valves[2];                      /* suction, discharge */
    double step_time;
    CylinderGas cylinder_end;
    CylinderGas guess_start, guess_end;
    int guess_valid;
} Kernel;

/* entry (r, col) of the system matrix of the `kernel` in scope */
#define A(r, col) kernel->a[(r) * kernel->nz + (col)]
/* shaft DOF index of bearing b's journal along axis 0 (x) or 1 (y) */
#define JOURNAL_DOF(kernel, b, axis) ((kernel)->cfg.journal_dofs[2 * (b) + (axis)])

static double pymod(double a, double b)
{   /* Python's float a % b (sign of b) */
    double m = fmod(a, b);
    if (m != 0.0 && ((b < 0.0) != (m < 0.0))) m += b;
    return m;
}

/* the failure record for Python: kind, bearing, eps, film, contact, change, then (cf_advance only)
 * time and step of the failure and 1 if it came after an accepted step rather than from a step */
static void fail_out(const Failure *f, double *out)
{
    memset(out, 0, FAIL_SIZE * sizeof(double));
    out[FAIL_KIND] = f->kind; out[FAIL_BEARING] = f->bearing; out[FAIL_EPS] = f->eps;
    out[FAIL_FILM_PARAMETER] = f->film_parameter; out[FAIL_PRESSURE] = f->pressure; out[FAIL_LIMIT] = f->limit;
    out[FAIL_CHANGE] = f->change; out[FAIL_GAS_DENSITY] = f->gas_density; out[FAIL_GAS_ENERGY] = f->gas_energy;
}
#endif
