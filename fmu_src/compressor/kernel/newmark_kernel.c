/* Compiled Newmark step of the compressor model: the same equations and algorithm as the Python
 * modules bearings.py and film_tables.py (film forces; the finite bearing's tables come from Python), mechanism.py (kinematics and Newton-Euler rows), loads.py
 * (motor and gas), system.py (the global matrix system, paper eq. 13) and integrator.py (Newmark
 * predictor-corrector with step rejection), ported line by line so that a whole advance runs
 * without a Python call per step. SI units throughout; every constant comes from the caller
 * (native.py builds the configuration from a parameter set). The Python modules stay the
 * reference: tests compare the two.
 *
 * Unknown order inside this file (z): the ndof shaft accelerations q'' first, then the 12
 * mechanism unknowns; equation order: the ndof shaft equations, then the 12 mechanism rows. With
 * the shaft numbered node by node, the matrix is banded apart from the crank-node and mechanism
 * rows and columns, and the LU (solve) works on that structure. The state buffer exchanged with
 * Python holds z in system.py's order (mechanism unknowns first).
 *
 * Where the arithmetic differs from numpy's on purpose: the shaft forces are Dot2 sums (dot2) and
 * the LU pivots on scaled rows (solve); both are more accurate, see there. Results agree with
 * the Python engine to rounding (tests/test_native.py).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TWO_PI 6.283185307179586
#define PI 3.141592653589793
#define NM 12          /* mechanism unknowns, mechanism.N_UNKNOWNS */
#define I_THETA 9      /* theta'' among the mechanism unknowns */
#define I_TORQUE_ROW 11

#include "contract.h"   /* generated from kernel_contract.py by native.build_kernel */

/* impedance table of the finite bearing (film_tables.FilmTable): values[(iu * (n_alpha + PAD) + ia) * NQ + q],
 * padded by one node before and two after on both axes; owned by Python */
#define TABLE_PAD 3
#define TABLE_NQ 5    /* (1 - eps)^2 f_r, (1 - eps)^2 f_t, (1 - eps)^2 g, cos phi_p, sin phi_p */
typedef struct {
    const double *values;
    int n_u, n_alpha;
    double du, dalpha;
} Table;

typedef struct {
    double radius, length, clearance, viscosity, contact;
    int theory, region;      /* THEORY_*, REGION_* codes */
    double stiffness_step;   /* bearings.STIFFNESS_STEP */
    Table table;             /* THEORY_FINITE only */
} Bearing;

typedef struct {
    double eps, att, cr, sr, wr, wt;
} Polar;

typedef struct {
    int kind, bearing;
    double eps, film, contact, change;
} Failure;

#define TAN_K(b) (TAN_UPPER_K + (TAN_LOWER_K - TAN_UPPER_K) * (b))   /* bearing b's K, C in the tangent data */
#define TAN_C(b) (TAN_UPPER_C + (TAN_LOWER_C - TAN_UPPER_C) * (b))

typedef struct {
    int ndof, n, nz;
    double cfg[CFG_SIZE];
    Bearing brg[2];
    int jdof[2][2], cdof[4], mdof[2];
    double *mass, *stiff, *damp, *gyro;   /* ndof x ndof, row-major */
    int *band_lo, *band_hi;               /* nonzero column range of each shaft row (union) */
    double *scale;                        /* n */
    double *base;                         /* nz x nz: shaft mass block, built once */
    double *a, *rhs, *z, *work;           /* nz x nz, nz, nz, 8 n + nz */
    double *next;                         /* the state buffer of a step being tried */
    int *row_end, *row_start0, *row_end0, *row_limit;   /* LU work; structure of the system */
    double inputs[IN_SIZE];
    Failure fail;
} Ctx;

/* ------------------------------------------------------------------ helpers */
static double pymod(double a, double b)
{   /* Python's float a % b (sign of b) */
    double m = fmod(a, b);
    if (m != 0.0 && ((b < 0.0) != (m < 0.0))) m += b;
    return m;
}

/* sum of a[j] x[j], lo <= j < hi, as if in twice the working precision (Ogita, Rump and Oishi's
 * Dot2: exact products by fma, exact sums by TwoSum). The shaft's elastic and damping forces are
 * sums of terms up to ~1e6 N that cancel to ~1 N (a rigid-body motion of the shaft has no elastic
 * force): summed plainly, their rounding (~1e-10 N) makes the forces rough in the positions, which
 * finite-difference Jacobians (scipy's) cannot take. numpy's BLAS matvec is accurate there too. */
#define DOT2_BODY(FMA)                                        \
    double s = 0.0, c = 0.0;                                  \
    for (int j = lo; j < hi; j++) {                           \
        double p = a[j] * x[j];                               \
        double ep = FMA(a[j], x[j], -p);                      \
        double t = s + p, z = t - s;                          \
        c += ep + ((s - (t - z)) + (p - z));                  \
        s = t;                                                \
    }                                                         \
    return s + c;

static double dot2_libm(const double *a, const double *x, int lo, int hi) { DOT2_BODY(fma) }
static double (*dot2)(const double *, const double *, int, int) = dot2_libm;
#if defined(__GNUC__) && defined(__x86_64__)
/* the same with the fma instruction inlined, chosen at run time where the CPU has it (the libm
 * call costs ~5 us a step); the results are identical, fma being exact either way */
__attribute__((target("fma"))) static double dot2_fma(const double *a, const double *x, int lo, int hi)
{
    DOT2_BODY(__builtin_fma)
}
#endif

/* ------------------------------------------------------------------ film integrals (bearings.py) */
static double sommerfeld_angle(double eps, double phi)
{
    double k = sqrt((1.0 - eps) / (1.0 + eps));
    double half = 0.5 * phi;
    return 2.0 * (atan2(k * sin(half), cos(half)) + TWO_PI * nearbyint(half / TWO_PI));
}

static void antiderivatives(double eps, double phi, double f[5])
{
    double s2 = 1.0 - eps * eps, s = sqrt(s2);
    double c = cos(phi), sn = sin(phi), d = 1.0 + eps * c;
    double g = sommerfeld_angle(eps, phi);
    double sg = s * sn / d, cg = (eps + c) / d, s2g = 2.0 * sg * cg;
    double inv_s5 = 1.0 / (s2 * s2 * s);
    f[0] = inv_s5 * (g - 2.0 * eps * sg + eps * eps * (0.5 * g + 0.25 * s2g));
    f[1] = inv_s5 * ((1.0 + eps * eps) * sg - eps * (0.5 * g + 0.25 * s2g) - eps * g);
    f[2] = inv_s5 * (0.5 * g + 0.25 * s2g - 2.0 * eps * sg + eps * eps * g);
    f[3] = -(c + 0.5 * eps * c * c) / (d * d);
    f[4] = -(c * c) / (2.0 * d * d);
}

static void integrals_from_zero(double eps, double phi, double f[6])
{
    double d0 = (1.0 + eps) * (1.0 + eps);
    antiderivatives(eps, phi, f);
    f[3] += (1.0 + 0.5 * eps) / d0;
    f[4] += 0.5 / d0;
    f[5] = f[0] - f[2];
}

/* ------------------------------------------------------------------ bearing (bearings.py) */
static int polar(const Bearing *b, double x, double y, double vx, double vy, double omega,
                 Polar *p, Failure *fail)
{
    if (!(isfinite(x) && isfinite(y) && isfinite(vx) && isfinite(vy) && isfinite(omega))) {
        fail->kind = FAILURE_NONFINITE_JOURNAL;
        return 0;
    }
    double e = hypot(x, y);
    p->eps = e / b->clearance;
    if (p->eps >= 1.0) {
        fail->kind = FAILURE_ECCENTRICITY; fail->eps = p->eps;
        return 0;
    }
    if (b->clearance - e < b->contact) {
        fail->kind = FAILURE_CONTACT; fail->eps = p->eps;
        fail->film = b->clearance - e; fail->contact = b->contact;
        return 0;
    }
    p->att = atan2(y, x);
    p->cr = cos(p->att); p->sr = sin(p->att);
    double wx = vx + 0.5 * omega * y, wy = vy - 0.5 * omega * x;
    p->wr = wx * p->cr + wy * p->sr;
    p->wt = -wx * p->sr + wy * p->cr;
    return 1;
}

static double long_constant(const Bearing *b)
{
    return 12.0 * b->viscosity * b->radius * b->radius / (b->clearance * b->clearance * b->clearance);
}

static double long_pressure(const Bearing *b, double eps, double wr, double wt, double phi)
{
    double f[6];
    integrals_from_zero(eps, phi, f);
    double kappa = 3.0 * eps / (2.0 + eps * eps);
    return long_constant(b) * (wr * f[3] - wt * (f[1] + kappa * f[0]));
}

static int long_extrema(double eps, double wr, double wt, double out[2])
{
    double kappa = 3.0 * eps / (2.0 + eps * eps);
    double amp = hypot(wr, wt);
    if (amp == 0.0 || fabs(kappa * wt) >= amp) return 0;
    double delta = atan2(wt, wr), base = asin(kappa * wt / amp);
    out[0] = pymod(delta + base, TWO_PI);
    out[1] = pymod(delta + PI - base, TWO_PI);
    return 2;
}

static double bisect_long_zero(const Bearing *b, double eps, double wr, double wt,
                               double lo, double hi, double p_lo, double p_hi)
{
    double kconst = long_constant(b), kappa = 3.0 * eps / (2.0 + eps * eps);
    double negligible = 1e-14 * (fabs(p_lo) > fabs(p_hi) ? fabs(p_lo) : fabs(p_hi));
    double a = lo, bb = hi, fa = p_lo, x = 0.5 * (a + bb);
    for (int i = 0; i < 60; i++) {
        double fx = long_pressure(b, eps, wr, wt, x);
        if (fabs(fx) <= negligible) return x;
        if ((fx > 0.0) == (fa > 0.0)) { a = x; fa = fx; } else bb = x;
        double d = 1.0 + eps * cos(x);
        double dp = kconst * (wr * sin(x) - wt * cos(x) - kappa * wt) / (d * d * d);
        double nx = dp != 0.0 ? x - fx / dp : 0.5 * (a + bb);
        if (!(a < nx && nx < bb)) nx = 0.5 * (a + bb);
        if (fabs(nx - x) < 1e-13) return nx;
        x = nx;
    }
    return x;
}

static void long_positive_arc(const Bearing *b, double eps, double wr, double wt, double *a, double *bb)
{
    double ext[2];
    if (long_extrema(eps, wr, wt, ext) < 2) {
        *a = 0.0;
        *bb = long_pressure(b, eps, wr, wt, PI) > 0.0 ? TWO_PI : 0.0;
        return;
    }
    double lo = ext[0] < ext[1] ? ext[0] : ext[1], hi = ext[0] < ext[1] ? ext[1] : ext[0];
    double p_lo = long_pressure(b, eps, wr, wt, lo), p_hi = long_pressure(b, eps, wr, wt, hi);
    if (p_lo * p_hi > 0.0) {
        *a = 0.0;
        *bb = p_lo > 0.0 ? TWO_PI : 0.0;
        return;
    }
    double root = bisect_long_zero(b, eps, wr, wt, lo, hi, p_lo, p_hi);
    if (p_lo > 0.0) { *a = 0.0; *bb = root; } else { *a = root; *bb = TWO_PI; }
}

static void region(const Bearing *b, double eps, double wr, double wt, double *a, double *bb)
{
    if (b->region == REGION_FIXED) { *a = 0.0; *bb = PI; return; }
    if (b->theory != THEORY_LONG) {
        *a = atan2(wt, wr) + 0.5 * PI;
        *bb = *a + PI;
        return;
    }
    long_positive_arc(b, eps, wr, wt, a, bb);
}

/* dp/dW_r, dp/dW_t of the long-bearing pressure at phi, from the antiderivatives f there
 * (integrals_from_zero without evaluating them again) */
static void long_boundary(double eps, double kk, double kappa, double phi, const double f[5], double out[2])
{
    if (phi == 0.0) { out[0] = out[1] = 0.0; return; }
    double d0 = (1.0 + eps) * (1.0 + eps);
    out[0] = kk * (f[3] + (1.0 + 0.5 * eps) / d0);
    out[1] = -kk * (f[1] + kappa * f[0]);
}

/* Catmull-Rom weights of the 4 nodes around t and their derivatives (film_tables._weights) */
static void cubic_weights(double t, double w[4], double dw[4])
{
    double t2 = t * t, t3 = t2 * t;
    w[0] = -0.5 * t3 + t2 - 0.5 * t; w[1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    w[2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t; w[3] = 0.5 * t3 - 0.5 * t2;
    dw[0] = -1.5 * t2 + 2.0 * t - 0.5; dw[1] = 4.5 * t2 - 5.0 * t;
    dw[2] = -4.5 * t2 + 4.0 * t + 0.5; dw[3] = 1.5 * t2 - t;
}

/* table quantities q0 .. q0 + nq - 1 at (eps, alpha) and their alpha derivatives, the first three
 * unscaled (film_tables.evaluate): bicubic convolution, linear in u = -ln(1 - eps) past the last node */
static void table_eval(const Table *tb, double eps, double alpha, int q0, int nq, double *val, double *dval)
{
    double u = -log1p(-eps), u_end = (tb->n_u - 1) * tb->du;
    double beyond = u > u_end ? u - u_end : 0.0;
    double x = (u < u_end ? u : u_end) / tb->du;
    int iu = (int)x;
    if (iu > tb->n_u - 2) iu = tb->n_u - 2;
    double a = pymod(alpha / tb->dalpha, (double)tb->n_alpha);
    int ia = (int)a;
    if (ia > tb->n_alpha - 1) ia = tb->n_alpha - 1;
    double wu[4], dwu[4], wa[4], dwa[4];
    cubic_weights(x - iu, wu, dwu);
    cubic_weights(a - ia, wa, dwa);
    int row = (tb->n_alpha + TABLE_PAD) * TABLE_NQ;
    double unscale = 1.0 / ((1.0 - eps) * (1.0 - eps));
    for (int q = q0; q < q0 + nq; q++) {
        double v = 0.0, dv = 0.0, vu = 0.0, dvu = 0.0;
        for (int k = 0; k < 4; k++) {
            const double *col = tb->values + (size_t)iu * row + (size_t)(ia + k) * TABLE_NQ + q;
            double along = 0.0, along_u = 0.0;
            for (int r = 0; r < 4; r++) {
                along += wu[r] * col[(size_t)r * row];
                along_u += dwu[r] * col[(size_t)r * row];
            }
            v += wa[k] * along; dv += dwa[k] * along;
            vu += wa[k] * along_u; dvu += dwa[k] * along_u;
        }
        dv /= tb->dalpha;
        if (beyond > 0.0) {
            v += beyond * vu / tb->du;
            dv += beyond * dvu / (tb->du * tb->dalpha);
        }
        if (q < 3) { v *= unscale; dv *= unscale; }
        val[q - q0] = v;
        if (dval) dval[q - q0] = dv;
    }
}

/* B = dF/dW of the tabulated finite film (bearings.JournalBearing._finite_force_matrix) */
static void finite_force_matrix(const Bearing *b, double eps, double wr, double wt, double m[4])
{
    double alpha = atan2(wt, wr), v[2], dv[2];
    table_eval(&b->table, eps, alpha, 0, 2, v, dv);
    double k = 12.0 * b->viscosity * pow(b->radius, 4) / (b->clearance * b->clearance * b->clearance);
    double ca = cos(alpha), sa = sin(alpha);
    double fr = k * v[0], ft = k * v[1], dfr = k * dv[0], dft = k * dv[1];
    m[0] = fr * ca - dfr * sa; m[1] = fr * sa + dfr * ca;
    m[2] = ft * ca - dft * sa; m[3] = ft * sa + dft * ca;
}

/* 2x2 matrix B (brr, brt, btr, btt) with (F_r, F_t) = B (W_r, W_t), N s/m */
static void force_matrix(const Bearing *b, double eps, double wr, double wt, double m[4])
{
    double a, bb, fa[5], fb[5], f[6];
    if (b->theory == THEORY_FINITE) { finite_force_matrix(b, eps, wr, wt, m); return; }
    region(b, eps, wr, wt, &a, &bb);
    antiderivatives(eps, a, fa);   /* film_integrals(eps, a, bb), keeping both ends for the long bearing */
    antiderivatives(eps, bb, fb);
    for (int i = 0; i < 5; i++) f[i] = fb[i] - fa[i];
    f[5] = f[0] - f[2];
    double cos1 = f[1], cos2 = f[2], sin1 = f[3], sincos = f[4], sin2 = f[5];
    if (b->theory != THEORY_LONG) {
        double k = -b->viscosity * b->radius * b->length * b->length * b->length
                   / (b->clearance * b->clearance * b->clearance);
        m[0] = k * cos2; m[1] = k * sincos; m[2] = k * sincos; m[3] = k * sin2;
        return;
    }
    double kk = long_constant(b), kappa = 3.0 * eps / (2.0 + eps * eps), rl = b->radius * b->length;
    double pa[2], pb[2];
    long_boundary(eps, kk, kappa, a, fa, pa);
    long_boundary(eps, kk, kappa, bb, fb, pb);
    double sa = sin(a), ca = cos(a), sb = sin(bb), cb = cos(bb);
    m[0] = rl * ((pb[0] * sb - pa[0] * sa) - kk * sin2);
    m[1] = rl * ((pb[1] * sb - pa[1] * sa) - kk * (-sincos - kappa * sin1));
    m[2] = rl * (-(pb[0] * cb - pa[0] * ca) + kk * sincos);
    m[3] = rl * (-(pb[1] * cb - pa[1] * ca) + kk * (-cos2 - kappa * cos1));
}

static void force_xy(const double m[4], const Polar *p, double *fx, double *fy)
{
    double fr = m[0] * p->wr + m[1] * p->wt, ft = m[2] * p->wr + m[3] * p->wt;
    *fx = fr * p->cr - ft * p->sr;
    *fy = fr * p->sr + ft * p->cr;
}

/* viscous friction torque on the journal, against omega (bearings.JournalBearing._friction) */
static double friction_torque(const Bearing *b, const Polar *p, const double m[4], double omega)
{
    double couette = TWO_PI * b->viscosity * omega * pow(b->radius, 3) * b->length
                     / (b->clearance * sqrt(1.0 - p->eps * p->eps));
    return couette + 0.5 * p->eps * b->clearance * (m[2] * p->wr + m[3] * p->wt);
}

/* film force and, unless torque is NULL, friction torque (bearings.JournalBearing.loads) */
static int bearing_loads(const Bearing *b, double x, double y, double vx, double vy, double omega,
                         double *fx, double *fy, double *torque, Failure *fail)
{
    Polar p;
    double m[4];
    if (!polar(b, x, y, vx, vy, omega, &p, fail)) return 0;
    force_matrix(b, p.eps, p.wr, p.wt, m);
    force_xy(m, &p, fx, fy);
    if (torque) *torque = friction_torque(b, &p, m, omega);
    return 1;
}

static int bearing_force(const Bearing *b, double x, double y, double vx, double vy, double omega,
                         double *fx, double *fy, Failure *fail)
{
    return bearing_loads(b, x, y, vx, vy, omega, fx, fy, NULL, fail);
}

/* stiffness K = -dF/dr (forward differences) and damping C = -dF/dv, row-major 2x2 */
static int bearing_jacobian(const Bearing *b, double x, double y, double vx, double vy, double omega,
                            double k[4], double c[4], Failure *fail)
{
    Polar p;
    double m[4], f0x, f0y;
    if (!polar(b, x, y, vx, vy, omega, &p, fail)) return 0;
    force_matrix(b, p.eps, p.wr, p.wt, m);
    double cr = p.cr, sr = p.sr, brr = m[0], brt = m[1], btr = m[2], btt = m[3];
    c[0] = -(cr * cr * brr - cr * sr * (brt + btr) + sr * sr * btt);
    c[1] = -(cr * sr * (brr - btt) + cr * cr * brt - sr * sr * btr);
    c[2] = -(cr * sr * (brr - btt) + cr * cr * btr - sr * sr * brt);
    c[3] = -(sr * sr * brr + cr * sr * (brt + btr) + cr * cr * btt);
    force_xy(m, &p, &f0x, &f0y);
    double forward = b->stiffness_step * b->clearance;
    for (int j = 0; j < 2; j++) {   /* as bearings.JournalBearing.jacobian: back where forward meets contact */
        double fx, fy, r = j == 0 ? x : y;
        double e = hypot(x + (j == 0 ? forward : 0.0), y + (j == 1 ? forward : 0.0));
        double step = r > 0.0 && b->clearance - e <= b->contact ? -forward : forward;
        if (!bearing_force(b, x + (j == 0 ? step : 0.0), y + (j == 1 ? step : 0.0), vx, vy, omega,
                           &fx, &fy, fail)) return 0;
        k[j] = -(fx - f0x) / step;
        k[2 + j] = -(fy - f0y) / step;
    }
    return 1;
}

static double p_max_of(const Bearing *b, double eps, double wr, double wt)
{
    double a, bb;
    if (b->theory == THEORY_FINITE) {
        double v;
        table_eval(&b->table, eps, atan2(wt, wr), 2, 1, &v, NULL);
        double p = 12.0 * b->viscosity * b->radius * b->radius / (b->clearance * b->clearance * b->clearance)
                   * hypot(wr, wt) * v;
        return p > 0.0 ? p : 0.0;
    }
    region(b, eps, wr, wt, &a, &bb);
    if (bb - a <= 0.0) return 0.0;
    if (b->theory == THEORY_LONG) {
        double cands[4] = {a, bb, 0.0, 0.0}, ext[2];
        int n = 2, m = long_extrema(eps, wr, wt, ext);
        for (int i = 0; i < m; i++)
            if (pymod(ext[i] - a, TWO_PI) <= bb - a) cands[n++] = ext[i];
        double best = -INFINITY;
        for (int i = 0; i < n; i++) {
            double v = cands[i] != 0.0 ? long_pressure(b, eps, wr, wt, cands[i]) : 0.0;
            if (v > best) best = v;
        }
        return best > 0.0 ? best : 0.0;
    }
    double scale = 1.5 * b->viscosity * b->length * b->length / (b->clearance * b->clearance * b->clearance);
    double best = -INFINITY, phi = a;
    for (int k = 0; k < 9; k++) {
        double f = a + (bb - a) * k / 8.0, d = 1.0 + eps * cos(f);
        double val = -(wr * cos(f) + wt * sin(f)) / (d * d * d);
        if (val > best) { best = val; phi = f; }
    }
    for (int i = 0; i < 20; i++) {
        double c = cos(phi), sn = sin(phi), d = 1.0 + eps * c;
        double g = -(wr * c + wt * sn), gp = wr * sn - wt * c;
        double nn = gp * d + 3.0 * eps * g * sn;
        double dn = -g * d + 2.0 * eps * gp * sn + 3.0 * eps * g * c;
        if (dn >= 0.0) break;
        double step = nn / dn;
        phi = phi - step;
        if (phi < a) phi = a;
        if (phi > bb) phi = bb;
        if (fabs(step) < 1e-12) break;
    }
    double d = 1.0 + eps * cos(phi);
    double value = scale * -(wr * cos(phi) + wt * sin(phi)) / (d * d * d);
    double out = value > scale * best ? value : scale * best;
    return out > 0.0 ? out : 0.0;
}

/* film results at a journal state (bearings.JournalBearing.film): fx, fy (N), eccentricity,
 * h_min (m), p_max (Pa), and into *torque (unless NULL) the friction torque (N m); with forces = 0
 * only h_min and p_max, the rest left as they are */
static int film(const Bearing *b, double x, double y, double vx, double vy, double omega, int forces,
                double o[5], double *torque, Failure *fail)
{
    Polar p;
    if (!polar(b, x, y, vx, vy, omega, &p, fail)) return 0;
    if (forces) {
        double m[4];
        force_matrix(b, p.eps, p.wr, p.wt, m);
        force_xy(m, &p, &o[0], &o[1]);
        o[2] = p.eps;
        if (torque) *torque = friction_torque(b, &p, m, omega);
    }
    o[3] = b->clearance * (1.0 - p.eps);
    o[4] = p_max_of(b, p.eps, p.wr, p.wt);
    return 1;
}

/* ------------------------------------------------------------------ exported bearing functions (tests) */
static void bearing_from(const double *bp, double stiffness_step, Bearing *b)
{
    b->radius = bp[BEARING_RADIUS]; b->length = bp[BEARING_LENGTH]; b->clearance = bp[BEARING_CLEARANCE];
    b->viscosity = bp[BEARING_VISCOSITY]; b->contact = bp[BEARING_CONTACT_THICKNESS];
    b->theory = (int)bp[BEARING_THEORY]; b->region = (int)bp[BEARING_REGION];
    b->stiffness_step = stiffness_step;
    b->table.values = NULL;
}

/* the table of a finite bearing: values (Python's array, kept alive there), dims = n_u, n_alpha, du, dalpha */
static void table_from(const double *values, const double *dims, Table *t)
{
    t->values = values;
    t->n_u = (int)dims[0]; t->n_alpha = (int)dims[1]; t->du = dims[2]; t->dalpha = dims[3];
}

/* the failure record for Python: kind, bearing, eps, film, contact, change, then (cf_advance only)
 * time and step of the failure and 1 if it came after an accepted step rather than from a step */
static void fail_out(const Failure *f, double *out)
{
    memset(out, 0, FAIL_SIZE * sizeof(double));
    out[FAIL_KIND] = f->kind; out[FAIL_BEARING] = f->bearing; out[FAIL_EPS] = f->eps; out[FAIL_FILM] = f->film;
    out[FAIL_CONTACT] = f->contact; out[FAIL_CHANGE] = f->change;
}

/* bp: the 8 bearing values and the stiffness step; table, dims: the finite bearing's table (else
 * NULL); out: fx, fy, K (4), C (4), h_min, p_max; returns 0 or the failure kind */
int cf_bearing(const double *bp, double stiffness_step, const double *table, const double *dims, double x, double y, double vx,
               double vy, double omega, double *out, double *fail)
{
    Bearing b;
    Failure f = {0};
    double o[5];
    bearing_from(bp, stiffness_step, &b);
    if (b.theory == THEORY_FINITE) table_from(table, dims, &b.table);
    if (!film(&b, x, y, vx, vy, omega, 1, o, NULL, &f) || !bearing_jacobian(&b, x, y, vx, vy, omega, out + BEARING_VALUE_K, out + BEARING_VALUE_C, &f)) {
        fail_out(&f, fail);
        return f.kind;
    }
    out[BEARING_VALUE_FX] = o[0]; out[BEARING_VALUE_FY] = o[1]; out[BEARING_VALUE_H_MIN] = o[3];
    out[BEARING_VALUE_P_MAX] = o[4];
    return 0;
}

/* cf_bearing at n states (x, y, vx, vy, omega each) into out (12 values each): many film
 * evaluations without a ctypes call each (tests, and the benchmark of one evaluation); returns 0 or
 * the first failure kind */
int cf_bearing_many(const double *bp, double stiffness_step, const double *table, const double *dims, const double *states, int n,
                    double *out, double *fail)
{
    for (int i = 0; i < n; i++) {
        const double *s = states + 5 * i;
        int kind = cf_bearing(bp, stiffness_step, table, dims, s[0], s[1], s[2], s[3], s[4],
                              out + BEARING_VALUE_SIZE * i, fail);
        if (kind) return kind;
    }
    return 0;
}

/* ------------------------------------------------------------------ loads (loads.py) */
static double motor_torque(const Ctx *c, double speed)
{
    double slip = 1.0 - speed / c->cfg[CFG_SYNCHRONOUS_SPEED];
    if (slip == 0.0) return 0.0;
    double sb = c->cfg[CFG_BREAKDOWN_SLIP];
    return 2.0 * c->cfg[CFG_BREAKDOWN_TORQUE] / (slip / sb + sb / slip);
}

static double shaft_torque(const Ctx *c, double speed)
{
    return c->inputs[IN_USE_TORQUE_INPUT] != 0.0 ? c->inputs[IN_CRANK_TORQUE] : motor_torque(c, speed);
}

static double cylinder_pressure(const Ctx *c, double xb, double dxb)
{
    if (c->inputs[IN_USE_PRESSURE_INPUT] != 0.0) return c->inputs[IN_GAS_PRESSURE];
    const double *g = c->cfg;
    double volume = g[CFG_CLEARANCE_VOLUME] + g[CFG_PISTON_AREA] * (g[CFG_CRANK_RADIUS] + g[CFG_ROD_LENGTH] - xb), p;
    if (dxb > 0.0) p = g[CFG_SUCTION_PRESSURE] * pow(g[CFG_MAX_VOLUME] / volume, g[CFG_POLYTROPIC_EXPONENT]);
    else p = g[CFG_DISCHARGE_PRESSURE] * pow(g[CFG_CLEARANCE_VOLUME] / volume, g[CFG_POLYTROPIC_EXPONENT]);
    if (p < g[CFG_SUCTION_PRESSURE]) p = g[CFG_SUCTION_PRESSURE];
    if (p > g[CFG_DISCHARGE_PRESSURE]) p = g[CFG_DISCHARGE_PRESSURE];
    return p;
}

/* ------------------------------------------------------------------ mechanism (mechanism.py) */
typedef struct {
    double theta, dtheta, xc, yc, beta, gamma, dxc, dyc, dbeta, dgamma;
} Crank;

typedef struct {
    double pin[3], jac[3][3], conv[3], xb, dxb, alpha, dalpha;
} Kin;

static void rot_x(double c, double s, int order, const double v[3], double o[3])
{
    double x = v[0], y = v[1], z = v[2];
    if (order == 0) { o[0] = x; o[1] = c * y - s * z; o[2] = s * y + c * z; }
    else if (order == 1) { o[0] = 0.0; o[1] = -s * y - c * z; o[2] = c * y - s * z; }
    else { o[0] = 0.0; o[1] = -c * y + s * z; o[2] = -s * y - c * z; }
}

static void rot_y(double c, double s, int order, const double v[3], double o[3])
{
    double x = v[0], y = v[1], z = v[2];
    if (order == 0) { o[0] = c * x + s * z; o[1] = y; o[2] = -s * x + c * z; }
    else if (order == 1) { o[0] = -s * x + c * z; o[1] = 0.0; o[2] = -c * x - s * z; }
    else { o[0] = -c * x - s * z; o[1] = 0.0; o[2] = s * x - c * z; }
}

static void xyz(double cb, double sb, double cg, double sg, int i, int j, const double zk[3], double o[3])
{
    double t[3];
    rot_y(cg, sg, j, zk, t);
    rot_x(cb, sb, i, t, o);
}

static int kinematics(const Ctx *c, const Crank *s, Kin *k, Failure *fail)
{
    double rc = c->cfg[CFG_CRANK_RADIUS], l = c->cfg[CFG_ROD_LENGTH];
    double ct = cos(s->theta), st = sin(s->theta), cb = cos(s->beta), sb = sin(s->beta);
    double cg = cos(s->gamma), sg = sin(s->gamma);
    double z0[3] = {rc * ct, rc * st, -c->cfg[CFG_PIN_OFFSET]}, z1[3] = {-rc * st, rc * ct, 0.0};
    double z2[3] = {-rc * ct, -rc * st, 0.0}, col[3];
    xyz(cb, sb, cg, sg, 0, 0, z0, k->pin);
    xyz(cb, sb, cg, sg, 0, 0, z1, col);
    for (int r = 0; r < 3; r++) k->jac[r][0] = col[r];
    xyz(cb, sb, cg, sg, 1, 0, z0, col);
    for (int r = 0; r < 3; r++) k->jac[r][1] = col[r];
    xyz(cb, sb, cg, sg, 0, 1, z0, col);
    for (int r = 0; r < 3; r++) k->jac[r][2] = col[r];
    double wt = s->dtheta, wb = s->dbeta, wg = s->dgamma;
    double t0[3], t1[3], t2[3], t3[3], t4[3], t5[3];
    xyz(cb, sb, cg, sg, 0, 0, z2, t0);
    xyz(cb, sb, cg, sg, 2, 0, z0, t1);
    xyz(cb, sb, cg, sg, 0, 2, z0, t2);
    xyz(cb, sb, cg, sg, 1, 0, z1, t3);
    xyz(cb, sb, cg, sg, 0, 1, z1, t4);
    xyz(cb, sb, cg, sg, 1, 1, z0, t5);
    for (int r = 0; r < 3; r++)
        k->conv[r] = t0[r] * (wt * wt) + t1[r] * (wb * wb) + t2[r] * (wg * wg)
                     + t3[r] * (2.0 * wt * wb) + t4[r] * (2.0 * wt * wg) + t5[r] * (2.0 * wb * wg);
    double vel0 = k->jac[0][0] * wt + k->jac[0][1] * wb + k->jac[0][2] * wg;
    double vel1 = k->jac[1][0] * wt + k->jac[1][1] * wb + k->jac[1][2] * wg;
    double sin_a = (k->pin[1] + s->yc) / l;
    if (!(fabs(sin_a) < 1.0)) { fail->kind = FAILURE_PIN_OUT_OF_REACH; return 0; }
    k->alpha = asin(sin_a);
    double cos_a = cos(k->alpha);
    k->dalpha = (vel1 + s->dyc) / (l * cos_a);
    k->xb = k->pin[0] + s->xc + l * cos_a;
    k->dxb = vel0 + s->dxc - l * sin_a * k->dalpha;
    return 1;
}

/* ------------------------------------------------------------------ the global system (system.py) */
#define A(r, col) c->a[(r) * c->nz + (col)]

static Crank crank_of(const Ctx *c, const double *x, const double *v)
{
    const double *q = x + 1, *dq = v + 1;
    const int *cd = c->cdof;
    Crank s = {x[0], v[0], q[cd[0]], q[cd[1]], q[cd[2]], q[cd[3]], dq[cd[0]], dq[cd[1]], dq[cd[2]], dq[cd[3]]};
    return s;
}

/* the Newton-Euler rows of mechanism.Mechanism.rows, written into c->a and c->rhs */
static void mechanism_rows(Ctx *c, const Crank *s, const Kin *k, double gas_force, double torque)
{
    const double *g = c->cfg;
    int m0 = c->ndof;   /* column of mechanism unknown j: m0 + j; row of mechanism equation i: m0 + i */
    const int *cd = c->cdof;
    double mp = g[CFG_PISTON_MASS], mcr = g[CFG_ROD_MASS], la = g[CFG_ROD_CM_FROM_CRANK_PIN], l = g[CFG_ROD_LENGTH], mc = g[CFG_CRANK_MASS], ec = g[CFG_CRANK_CM_OFFSET];
    double sa = sin(k->alpha), ca = cos(k->alpha), da2 = k->dalpha * k->dalpha, lb = l - la;
    double st = sin(s->theta), ct = cos(s->theta);
    double rx = k->pin[0], ry = k->pin[1], rz = k->pin[2];
    enum { FBX, FBY, FBZ, NY, NZ, FAX, FAY, FAZ, FCZ, TDD, XDD, ADD };
#define M(i, j) A(m0 + (i), m0 + (j))
#define MC(i, j) A(m0 + (i), cd[j])
    double *rhs = c->rhs + m0;
    M(0, XDD) = mp; M(0, FBX) = -1.0; rhs[0] = gas_force;
    M(1, FBY) = -1.0; M(1, NY) = -1.0; rhs[1] = 0.0;
    M(2, FBZ) = -1.0; M(2, NZ) = -1.0; rhs[2] = 0.0;
    M(3, XDD) = mcr; M(3, ADD) = mcr * lb * sa; M(3, FAX) = -1.0; M(3, FBX) = 1.0;
    rhs[3] = -mcr * lb * ca * da2;
    M(4, ADD) = mcr * lb * ca; M(4, FAY) = -1.0; M(4, FBY) = 1.0;
    rhs[4] = mcr * lb * sa * da2;
    M(5, FAZ) = -1.0; M(5, FBZ) = 1.0; M(5, TDD) = mcr * k->jac[2][0];
    MC(5, 2) = mcr * k->jac[2][1]; MC(5, 3) = mcr * k->jac[2][2];
    rhs[5] = -mcr * k->conv[2];
    M(6, ADD) = g[CFG_ROD_INERTIA]; M(6, FAX) = -la * sa; M(6, FAY) = -la * ca; M(6, FBX) = -lb * sa; M(6, FBY) = -lb * ca;
    rhs[6] = 0.0;
    M(7, XDD) = 1.0; M(7, ADD) = l * sa; M(7, TDD) = -k->jac[0][0];
    MC(7, 0) = -1.0; MC(7, 2) = -k->jac[0][1]; MC(7, 3) = -k->jac[0][2];
    rhs[7] = k->conv[0] - l * ca * da2;
    M(8, ADD) = l * ca; M(8, TDD) = -k->jac[1][0];
    MC(8, 1) = -1.0; MC(8, 2) = -k->jac[1][1]; MC(8, 3) = -k->jac[1][2];
    rhs[8] = k->conv[1] + l * sa * da2;
    M(9, FBZ) = 1.0; rhs[9] = 0.0;
    M(10, FCZ) = 1.0; M(10, FAZ) = -1.0; rhs[10] = 0.0;
    M(11, TDD) = g[CFG_POLAR_INERTIA]; MC(11, 0) = -mc * ec * st; MC(11, 1) = mc * ec * ct;
    M(11, FAY) = rx; M(11, FAX) = -ry;
    rhs[11] = torque;
    /* what the mechanism adds to the crank-node rows of the shaft */
    A(cd[0], m0 + FAX) = 1.0; A(cd[1], m0 + FAY) = 1.0;
    A(cd[0], m0 + TDD) = -mc * ec * st; A(cd[1], m0 + TDD) = mc * ec * ct;
    A(cd[2], m0 + FAY) = -rz; A(cd[2], m0 + FAZ) = ry;
    A(cd[3], m0 + FAX) = rz; A(cd[3], m0 + FAZ) = -rx;
    c->rhs[cd[0]] += mc * ec * s->dtheta * s->dtheta * ct;
    c->rhs[cd[1]] += mc * ec * s->dtheta * s->dtheta * st;
#undef M
#undef MC
}

/* global matrix c->a and right-hand side c->rhs at X = x, V = v (paper eq. 13) */
static int equations(Ctx *c, const double *x, const double *v)
{
    Crank s = crank_of(c, x, v);
    Kin k;
    if (!kinematics(c, &s, &k, &c->fail)) return 0;
    double p = cylinder_pressure(c, k.xb, k.dxb);
    double gas_force = -(p - c->cfg[CFG_SHELL_PRESSURE]) * c->cfg[CFG_PISTON_AREA];
    memcpy(c->a, c->base, sizeof(double) * c->nz * c->nz);
    const double *q = x + 1, *dq = v + 1;
    int nd = c->ndof;
    for (int i = 0; i < nd; i++) {
        /* three separate sums, as system.py: summed together, the damping terms would be rounded
         * at the level of the elastic ones */
        int lo = c->band_lo[i], hi = c->band_hi[i];
        double gd = 0.0;
        for (int j = lo; j < hi; j++) gd += c->gyro[i * nd + j] * dq[j];
        c->rhs[i] = -dot2(c->damp + i * nd, dq, lo, hi) - s.dtheta * gd - dot2(c->stiff + i * nd, q, lo, hi);
    }
    mechanism_rows(c, &s, &k, gas_force, shaft_torque(c, s.dtheta));
    for (int b = 0; b < 2; b++) {
        int i = c->jdof[b][0], j = c->jdof[b][1];
        double fx, fy, friction;
        if (!bearing_loads(&c->brg[b], q[i], q[j], dq[i], dq[j], v[0], &fx, &fy, &friction, &c->fail)) {
            c->fail.bearing = b;
            return 0;
        }
        c->rhs[i] += fx + c->inputs[IN_PRELOAD_X];
        c->rhs[j] += fy + c->inputs[IN_PRELOAD_Y];
        c->rhs[nd + I_TORQUE_ROW] -= friction;   /* against the rotation; left out of the chord, as in Python */
    }
    double phase = s.theta + c->cfg[CFG_UNBALANCE_PHASE], w2 = c->cfg[CFG_UNBALANCE] * s.dtheta * s.dtheta;
    c->rhs[c->mdof[0]] += w2 * cos(phase);
    c->rhs[c->mdof[1]] += w2 * sin(phase);
    return 1;
}

/* tangent data at (x, v): omega, motor slope -dT/domega, per bearing K and C (2x2) */
static int tangents(Ctx *c, const double *x, const double *v, double *tan)
{
    tan[TAN_OMEGA] = v[0];
    tan[TAN_MOTOR_SLOPE] = 0.0;
    if (c->inputs[IN_USE_TORQUE_INPUT] == 0.0) {
        double h = c->cfg[CFG_MOTOR_SLOPE_STEP] * c->cfg[CFG_SYNCHRONOUS_SPEED];   /* as system.CompressorSystem.tangents */
        tan[TAN_MOTOR_SLOPE] = -(motor_torque(c, v[0] + h) - motor_torque(c, v[0] - h)) / (2.0 * h);
    }
    for (int b = 0; b < 2; b++) {
        int i = 1 + c->jdof[b][0], j = 1 + c->jdof[b][1];
        if (!bearing_jacobian(&c->brg[b], x[i], x[j], v[i], v[j], v[0], tan + TAN_K(b), tan + TAN_C(b),
                              &c->fail)) {
            c->fail.bearing = b;
            return 0;
        }
    }
    return 1;
}

/* add the chord bh2 Kt + gh Ct to the X-DOF block and chord a_k to the right-hand side */
static void add_chord(Ctx *c, const double *tan, double bh2, double gh, const double *a_k)
{
    int nd = c->ndof, m0 = nd;
    const double *ak = a_k + 1;
    for (int i = 0; i < nd; i++) {
        double extra = 0.0;
        for (int j = c->band_lo[i]; j < c->band_hi[i]; j++) {
            double ch = bh2 * c->stiff[i * nd + j] + gh * (c->damp[i * nd + j] + tan[TAN_OMEGA] * c->gyro[i * nd + j]);
            A(i, j) += ch;
            extra += ch * ak[j];
        }
        c->rhs[i] += extra;
    }
    for (int b = 0; b < 2; b++) {
        const double *kb = tan + TAN_K(b), *cb = tan + TAN_C(b);
        for (int r = 0; r < 2; r++)
            for (int col = 0; col < 2; col++) {
                int i = c->jdof[b][r], j = c->jdof[b][col];
                double ch = bh2 * kb[2 * r + col] + gh * cb[2 * r + col];
                A(i, j) += ch;
                c->rhs[i] += ch * ak[j];
            }
    }
    double ch = gh * tan[TAN_MOTOR_SLOPE];
    A(m0 + I_TORQUE_ROW, m0 + I_THETA) += ch;
    c->rhs[m0 + I_TORQUE_ROW] += ch * a_k[0];
}

/* solve c->a z = c->rhs into c->z: LU with scaled partial pivoting (a row's candidate pivot
 * relative to the row's largest entry: the rows mix forces, moments and kinematic constraints;
 * measured backward error 1e-18 where plain partial pivoting gives 7e-15). It works on the
 * structure set up in cf_new: row i has its nonzeros in [row_start0, row_end0) as assembled, and
 * no row below row_limit[k] has a nonzero in column k, before or after eliminations and swaps
 * (row_limit grows with k). So a column's pivot search and eliminations visit only the rows
 * down to row_limit[k], and each row operation stops at the pivot row's last nonzero. */
static int solve(Ctx *c)
{
    int n = c->nz;
    double *a = c->a, *b = c->rhs;
    int *end = c->row_end;
    double *inv_row_max = c->work + 8 * c->n;   /* implicit row scaling for the pivot choice */
    memcpy(end, c->row_end0, sizeof(int) * n);
    for (int i = 0; i < n; i++) {
        double big = 0.0;
        for (int j = c->row_start0[i]; j < end[i]; j++) if (fabs(a[i * n + j]) > big) big = fabs(a[i * n + j]);
        if (!(big > 0.0)) { c->fail.kind = FAILURE_SINGULAR; return 0; }
        inv_row_max[i] = 1.0 / big;
    }
    for (int k = 0; k < n; k++) {
        int p = k, last = c->row_limit[k];
        double best = fabs(a[k * n + k]) * inv_row_max[k];
        for (int i = k + 1; i <= last; i++) {
            double v = fabs(a[i * n + k]) * inv_row_max[i];
            if (v > best) { best = v; p = i; }
        }
        if (!(best > 0.0)) { c->fail.kind = FAILURE_SINGULAR; return 0; }
        if (p != k) {
            int e = end[p] > end[k] ? end[p] : end[k];
            for (int j = k; j < e; j++) { double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t; }
            double t = b[k]; b[k] = b[p]; b[p] = t;
            int te = end[k]; end[k] = end[p]; end[p] = te;
            t = inv_row_max[k]; inv_row_max[k] = inv_row_max[p]; inv_row_max[p] = t;
        }
        double inv = 1.0 / a[k * n + k];
        const double *rk = a + k * n;
        int ek = end[k];
        for (int i = k + 1; i <= last; i++) {
            double *ri = a + i * n;
            if (ri[k] == 0.0) continue;
            double f = ri[k] * inv;
            ri[k] = 0.0;
            for (int j = k + 1; j < ek; j++) ri[j] -= f * rk[j];
            b[i] -= f * b[k];
            if (ek > end[i]) end[i] = ek;
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        double s = b[k];
        const double *rk = a + k * n;
        for (int j = k + 1; j < end[k]; j++) s -= rk[j] * c->z[j];
        c->z[k] = s / rk[k];
        if (!isfinite(c->z[k])) { c->fail.kind = FAILURE_NONFINITE_SOLUTION; return 0; }
    }
    return 1;
}
#undef A

/* accelerations of the Newmark DOFs X = (theta, q) from the solution z */
static void accelerations(const Ctx *c, double *acc)
{
    acc[0] = c->z[c->ndof + I_THETA];
    for (int d = 0; d < c->ndof; d++) acc[1 + d] = c->z[d];
}

/* ------------------------------------------------------------------ set-up */
void cf_free(Ctx *c);
int cf_state_size(Ctx *c);

Ctx *cf_new(const double *cfg, int count, const double *mass, const double *stiff, const double *damp,
            const double *gyro, const double *scale)
{
    if (count != CFG_SIZE) return NULL;
    Ctx *c = calloc(1, sizeof(Ctx));
    if (!c) return NULL;
#if defined(__GNUC__) && defined(__x86_64__)
    if (__builtin_cpu_supports("fma")) dot2 = dot2_fma;
#endif
    memcpy(c->cfg, cfg, sizeof(c->cfg));
    int nd = c->ndof = (int)cfg[CFG_NDOF];
    c->n = nd + 1;
    c->nz = nd + NM;
    bearing_from(cfg + CFG_UPPER_BEARING, cfg[CFG_STIFFNESS_STEP], &c->brg[0]);
    bearing_from(cfg + CFG_LOWER_BEARING, cfg[CFG_STIFFNESS_STEP], &c->brg[1]);
    const double *d = cfg + CFG_JOURNAL_DOFS;
    c->jdof[0][0] = (int)d[0]; c->jdof[0][1] = (int)d[1]; c->jdof[1][0] = (int)d[2]; c->jdof[1][1] = (int)d[3];
    for (int i = 0; i < 4; i++) c->cdof[i] = (int)cfg[CFG_CRANK_DOFS + i];
    c->mdof[0] = (int)cfg[CFG_MOTOR_DOFS]; c->mdof[1] = (int)cfg[CFG_MOTOR_DOFS + 1];
    size_t mat = sizeof(double) * nd * nd;
    c->mass = malloc(mat); c->stiff = malloc(mat); c->damp = malloc(mat); c->gyro = malloc(mat);
    c->band_lo = malloc(sizeof(int) * nd); c->band_hi = malloc(sizeof(int) * nd);
    c->scale = malloc(sizeof(double) * c->n);
    c->base = calloc((size_t)c->nz * c->nz, sizeof(double));
    c->a = malloc(sizeof(double) * c->nz * c->nz);
    c->rhs = malloc(sizeof(double) * c->nz);
    c->z = malloc(sizeof(double) * c->nz);
    c->work = malloc(sizeof(double) * (8 * c->n + c->nz));
    c->row_end = malloc(sizeof(int) * c->nz);
    c->row_start0 = malloc(sizeof(int) * c->nz);
    c->row_end0 = malloc(sizeof(int) * c->nz);
    c->row_limit = malloc(sizeof(int) * c->nz);
    c->next = malloc(sizeof(double) * cf_state_size(c));
    if (!(c->mass && c->stiff && c->damp && c->gyro && c->band_lo && c->band_hi && c->scale && c->base
          && c->a && c->rhs && c->z && c->work && c->row_end && c->row_start0 && c->row_end0 && c->row_limit
          && c->next)) {
        cf_free(c);
        return NULL;
    }
    memcpy(c->mass, mass, mat); memcpy(c->stiff, stiff, mat); memcpy(c->damp, damp, mat); memcpy(c->gyro, gyro, mat);
    memcpy(c->scale, scale, sizeof(double) * c->n);
    for (int i = 0; i < nd; i++) {
        int lo = nd, hi = 0;
        for (int j = 0; j < nd; j++) {
            int k = i * nd + j;
            if (mass[k] != 0.0 || stiff[k] != 0.0 || damp[k] != 0.0 || gyro[k] != 0.0) {
                if (j < lo) lo = j;
                hi = j + 1;
            }
        }
        c->band_lo[i] = lo < hi ? lo : 0;
        c->band_hi[i] = hi;
        for (int j = 0; j < nd; j++) c->base[i * c->nz + j] = mass[i * nd + j];
    }
    /* where each row of the system can have nonzeros: a shaft row in its band (the film chord
     * acts within a node), a crank-node row also on the mechanism unknowns; a mechanism row on
     * the crank-node accelerations and the mechanism unknowns (see equations, add_chord) */
    int crank_lo = c->cdof[0];
    for (int i = 1; i < 4; i++) if (c->cdof[i] < crank_lo) crank_lo = c->cdof[i];
    for (int i = 0; i < c->nz; i++) {
        int crank_row = 0;
        for (int k = 0; k < 4; k++) crank_row |= i == c->cdof[k];
        c->row_start0[i] = i < nd ? c->band_lo[i] : crank_lo;
        c->row_end0[i] = i < nd && !crank_row ? c->band_hi[i] : c->nz;
    }
    for (int k = 0; k < c->nz; k++) {
        int last = k;
        for (int i = 0; i < c->nz; i++) if (c->row_start0[i] <= k && i > last) last = i;
        c->row_limit[k] = k > 0 && c->row_limit[k - 1] > last ? c->row_limit[k - 1] : last;
    }
    return c;
}

/* hand the kernel the impedance table of finite bearing `which` (0 upper, 1 lower); Python keeps
 * the array alive as long as the context */
void cf_set_table(Ctx *c, int which, const double *values, const double *dims)
{
    table_from(values, dims, &c->brg[which].table);
}

void cf_free(Ctx *c)
{
    if (!c) return;
    free(c->mass); free(c->stiff); free(c->damp); free(c->gyro); free(c->band_lo); free(c->band_hi);
    free(c->scale); free(c->base); free(c->a); free(c->rhs); free(c->z); free(c->work);
    free(c->row_end); free(c->row_start0); free(c->row_end0); free(c->row_limit); free(c->next);
    free(c);
}

/* the contract as compiled (contract.h): every field's group, name, offset and size, for native.py
 * to compare with kernel_contract.py's; *count: the number of fields */
const ContractField *cf_contract(int *count)
{
    *count = (int)(sizeof(CONTRACT) / sizeof(CONTRACT[0]));
    return CONTRACT;
}

/* ------------------------------------------------------------------ exported system functions (tests) */
/* matrix and right-hand side in this file's order; returns 0 or the failure kind */
int cf_equations(Ctx *c, const double *inputs, const double *x, const double *v, double *a, double *rhs,
                 double *fail)
{
    memcpy(c->inputs, inputs, sizeof(c->inputs));
    memset(&c->fail, 0, sizeof(c->fail));
    if (!equations(c, x, v)) { fail_out(&c->fail, fail); return c->fail.kind; }
    memcpy(a, c->a, sizeof(double) * c->nz * c->nz);
    memcpy(rhs, c->rhs, sizeof(double) * c->nz);
    return 0;
}

/* the solution z of the system at (x, v) in system.py's order (mechanism unknowns first) */
static void z_to_python(const Ctx *c, double *out)
{
    memcpy(out, c->z + c->ndof, sizeof(double) * NM);
    memcpy(out + NM, c->z, sizeof(double) * c->ndof);
}

int cf_solve(Ctx *c, const double *inputs, const double *x, const double *v, double *z, double *fail)
{
    memcpy(c->inputs, inputs, sizeof(c->inputs));
    memset(&c->fail, 0, sizeof(c->fail));
    if (!equations(c, x, v) || !solve(c)) { fail_out(&c->fail, fail); return c->fail.kind; }
    z_to_python(c, z);
    return 0;
}

/* ------------------------------------------------------------------ Newmark step (integrator.py) */
#define ST_X(s) ((s) + ST_SIZE)
#define ST_V(s) ((s) + ST_SIZE + c->n)
#define ST_A(s) ((s) + ST_SIZE + 2 * c->n)
#define ST_Z(s) ((s) + ST_SIZE + 3 * c->n)

int cf_state_size(Ctx *c) { return ST_SIZE + 3 * c->n + c->nz; }

/* one step of size h from state s into the state `out` (same layout); 1 if converged */
static int try_step(Ctx *c, const double *s, double h, double *out)
{
    const double *g = c->cfg;
    int n = c->n;
    double beta = g[CFG_NEWMARK_BETA], gamma = g[CFG_NEWMARK_GAMMA];
    double *xp = c->work, *vp = xp + n, *a_k = vp + n, *x_k = a_k + n, *v_k = x_k + n, *a_new = v_k + n;
    double *tan_x = a_new + n, *tan_v = tan_x + n;
    const double *x = ST_X(s), *v = ST_V(s), *a = ST_A(s);
    double t1 = s[ST_T] + h;
    for (int i = 0; i < n; i++) {
        xp[i] = x[i] + h * v[i] + h * h * (0.5 - beta) * a[i];
        vp[i] = v[i] + h * (1.0 - gamma) * a[i];
    }
    if (g[CFG_HEUN] != 0.0) {
        for (int i = 0; i < n; i++) { x_k[i] = x[i] + h * v[i]; v_k[i] = v[i] + h * a[i]; }
        if (!equations(c, x_k, v_k) || !solve(c)) return 0;
        accelerations(c, a_k);
    } else {
        memcpy(a_k, a, sizeof(double) * n);
    }
    double bh2 = beta * h * h, gh = gamma * h;
    double tan[TAN_SIZE];
    for (int i = 0; i < n; i++) { tan_x[i] = xp[i] + bh2 * a_k[i]; tan_v[i] = vp[i] + gh * a_k[i]; }
    if (!tangents(c, tan_x, tan_v, tan)) return 0;
    for (int i = 0; i < n; i++) x_k[i] = xp[i] + bh2 * a_k[i];
    int max_iter = (int)g[CFG_MAX_ITERATIONS];
    double change = 0.0;
    for (int it = 1; it <= max_iter; it++) {
        for (int i = 0; i < n; i++) v_k[i] = vp[i] + gh * a_k[i];
        if (!equations(c, x_k, v_k)) return 0;
        add_chord(c, tan, bh2, gh, a_k);
        if (!solve(c)) return 0;
        accelerations(c, a_new);
        change = 0.0;
        for (int i = 0; i < n; i++) {
            double xn = xp[i] + bh2 * a_new[i];
            double d = fabs(xn - x_k[i]) / c->scale[i];
            if (d > change || isnan(d)) change = d;
            x_k[i] = xn;
            a_k[i] = a_new[i];
        }
        if (change <= g[CFG_TOLERANCE]) {
            memcpy(out, s, sizeof(double) * ST_SIZE);   /* tracker and counters carried over */
            out[ST_T] = t1;
            out[ST_STEPS] = s[ST_STEPS] + 1;
            out[ST_ITERATIONS] = it;
            memcpy(ST_X(out), x_k, sizeof(double) * n);
            for (int i = 0; i < n; i++) ST_V(out)[i] = vp[i] + gh * a_k[i];
            memcpy(ST_A(out), a_k, sizeof(double) * n);
            z_to_python(c, ST_Z(out));
            return 1;
        }
    }
    c->fail.kind = FAILURE_NOT_CONVERGED;
    c->fail.change = change;
    return 0;
}

/* per-step film extremes and revolution bookkeeping (model.RevolutionTracker.update) */
static int on_step(Ctx *c, double *s, double *rows, int *n_rows)
{
    const double *x = ST_X(s), *v = ST_V(s);
    double hmin[2], pmax[2], radius[2];
    for (int b = 0; b < 2; b++) {
        int i = 1 + c->jdof[b][0], j = 1 + c->jdof[b][1];
        double o[5];
        if (!film(&c->brg[b], x[i], x[j], v[i], v[j], v[0], 0, o, NULL, &c->fail)) {
            c->fail.bearing = b;
            return 0;
        }
        hmin[b] = o[3];
        pmax[b] = o[4];
        radius[b] = hypot(x[i], x[j]);
    }
    double t = s[ST_T], theta = x[0];
    double index = floor((theta - s[ST_THETA0]) / TWO_PI);
    if (index > s[ST_REV_INDEX]) {
        double t_prev = s[ST_LAST_T], theta_prev = s[ST_LAST_THETA];
        double target = s[ST_THETA0] + TWO_PI * index;
        double t_cross = t_prev + (t - t_prev) * (target - theta_prev) / (theta - theta_prev);
        double *row = rows + ROW_SIZE * (*n_rows)++;
        row[ROW_INDEX] = s[ST_REV_INDEX]; row[ROW_T_START] = s[ST_REV_T_START]; row[ROW_T_END] = t_cross;
        row[ROW_MEAN_SPEED] = TWO_PI / (t_cross - s[ST_REV_T_START]);
        for (int b = 0; b < 2; b++) {
            double *extremes = row + (ROW_LOWER_H_MIN - ROW_UPPER_H_MIN) * b;   /* bearing b's */
            extremes[ROW_UPPER_H_MIN] = s[ST_REV_H_MIN + b];
            extremes[ROW_UPPER_P_MAX] = s[ST_REV_P_MAX + b];
            extremes[ROW_UPPER_RADIUS] = s[ST_REV_RADIUS + b];
            s[ST_REV_H_MIN + b] = INFINITY;
            s[ST_REV_P_MAX + b] = 0.0;
            s[ST_REV_RADIUS + b] = 0.0;
        }
        s[ST_REV_INDEX] = index;
        s[ST_REV_T_START] = t_cross;
    }
    s[ST_LAST_T] = t;
    s[ST_LAST_THETA] = theta;
    for (int b = 0; b < 2; b++) {
        if (hmin[b] < s[ST_REV_H_MIN + b]) s[ST_REV_H_MIN + b] = hmin[b];
        if (pmax[b] > s[ST_REV_P_MAX + b]) s[ST_REV_P_MAX + b] = pmax[b];
        if (radius[b] > s[ST_REV_RADIUS + b]) s[ST_REV_RADIUS + b] = radius[b];
        if (hmin[b] < s[ST_STEP_H_MIN + b]) s[ST_STEP_H_MIN + b] = hmin[b];
        if (pmax[b] > s[ST_STEP_P_MAX + b]) s[ST_STEP_P_MAX + b] = pmax[b];
    }
    return 1;
}

/* Integrate the state buffer s in place to t_end (integrator.NewmarkIntegrator.advance).
 * Completed revolutions go to rows (max_rows of ROW_SIZE); when it is full the call returns
 * ADVANCE_ROWS_FULL after a whole step and is to be called again. ADVANCE_FAILED: fail holds the last failure
 * (kind, bearing, eps, film, contact, change) and fail[6], fail[7] the time and step of it; the
 * state is left at the last accepted step. */
int cf_advance(Ctx *c, const double *inputs, double *s, double t_end, double *rows, int max_rows,
               int *n_rows, double *fail)
{
    memcpy(c->inputs, inputs, sizeof(c->inputs));
    *n_rows = 0;
    int size = cf_state_size(c);
    double *next = c->next;
    const double *g = c->cfg;
    double t_fail = 0.0, h_fail = 0.0;
    int code = ADVANCE_DONE, after_step = 0;
    memset(&c->fail, 0, sizeof(c->fail));
    Failure last = {0};
    double tiny = 1e-15 * (fabs(t_end) > 1.0 ? fabs(t_end) : 1.0);
    while (s[ST_T] < t_end - tiny) {
        double h = s[ST_H] < t_end - s[ST_T] ? s[ST_H] : t_end - s[ST_T];
        memset(&c->fail, 0, sizeof(c->fail));
        if (!try_step(c, s, h, next)) {
            last = c->fail;
            t_fail = s[ST_T] + h;
            h_fail = h;
            s[ST_H] = 0.5 * h;
            s[ST_REJECTED] += 1.0;
            if (s[ST_H] < g[CFG_MIN_STEP]) { code = ADVANCE_FAILED; break; }
            continue;
        }
        if (next[ST_ITERATIONS] <= g[CFG_EASY_ITERATIONS] && h >= s[ST_H] * 0.999) {   /* not cut short by t_end */
            double grown = s[ST_H] * g[CFG_STEP_GROWTH];
            next[ST_H] = grown < g[CFG_MAX_STEP] ? grown : g[CFG_MAX_STEP];
        }
        if (!on_step(c, next, rows, n_rows)) {
            last = c->fail;
            t_fail = next[ST_T];
            h_fail = h;
            after_step = 1;
            code = ADVANCE_FAILED;
            break;
        }
        memcpy(s, next, sizeof(double) * size);
        if (*n_rows >= max_rows) { code = ADVANCE_ROWS_FULL; break; }
    }
    if (code == ADVANCE_FAILED) {
        fail_out(&last, fail);
        fail[FAIL_T] = t_fail;
        fail[FAIL_H] = h_fail;
        fail[FAIL_AFTER_STEP] = after_step;
    }
    return code;
}

/* ------------------------------------------------------------------ outputs (model.CompressorModel.outputs) */
/* out: piston position and velocity, rod angle, cylinder pressure, shaft torque, then per bearing
 * fx, fy, eccentricity, h_min, p_max, then the two friction torques (OUTPUT_SIZE values); returns 0
 * or the failure kind */

int cf_outputs(Ctx *c, const double *inputs, const double *x, const double *v, double *out, double *fail)
{
    memcpy(c->inputs, inputs, sizeof(c->inputs));
    memset(&c->fail, 0, sizeof(c->fail));
    Crank s = crank_of(c, x, v);
    Kin k;
    if (!kinematics(c, &s, &k, &c->fail)) { fail_out(&c->fail, fail); return c->fail.kind; }
    out[OUTPUT_PISTON_POSITION] = k.xb; out[OUTPUT_PISTON_VELOCITY] = k.dxb; out[OUTPUT_ROD_ANGLE] = k.alpha;
    out[OUTPUT_CYLINDER_PRESSURE] = cylinder_pressure(c, k.xb, k.dxb);
    out[OUTPUT_SHAFT_TORQUE] = shaft_torque(c, s.dtheta);
    for (int b = 0; b < 2; b++) {
        int i = 1 + c->jdof[b][0], j = 1 + c->jdof[b][1];
        if (!film(&c->brg[b], x[i], x[j], v[i], v[j], v[0], 1, out + OUTPUT_UPPER_FX + (OUTPUT_LOWER_FX - OUTPUT_UPPER_FX) * b,
                  out + OUTPUT_UPPER_FRICTION_TORQUE + b, &c->fail)) {
            c->fail.bearing = b;
            fail_out(&c->fail, fail);
            return c->fail.kind;
        }
    }
    return 0;
}
