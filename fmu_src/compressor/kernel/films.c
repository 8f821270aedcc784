/* films.c: what every film theory shares (bearings.JournalBearing): the journal state in the film's
 * frame, the force from a theory's force matrix, the friction torque, the stiffness and damping,
 * the film extremes; and the table of theories, selected by a bearing's theory code (contract.h's
 * THEORY_*, kernel_contract.THEORY_CODES). A theory is one file with a force matrix and a peak
 * pressure; adding one is a line in FILM_THEORIES. */
typedef struct {
    /* the 2x2 matrix B (brr, brt, btr, btt) with (F_r, F_t) = B (W_r, W_t), N s/m */
    void (*force_matrix)(const Bearing *b, double eps, double wr, double wt, double m[4]);
    /* the peak film pressure, Pa (>= 0) */
    double (*p_max)(const Bearing *b, double eps, double wr, double wt);
} FilmTheory;

static const FilmTheory FILM_THEORIES[] = {
    [THEORY_SHORT] = {short_force_matrix, short_p_max},
    [THEORY_LONG] = {long_force_matrix, long_p_max},
    [THEORY_FINITE] = {finite_force_matrix, finite_p_max},
};
#define THEORY_COUNT ((int)(sizeof(FILM_THEORIES) / sizeof(FILM_THEORIES[0])))

static void force_matrix(const Bearing *b, double eps, double wr, double wt, double m[4])
{
    FILM_THEORIES[b->theory].force_matrix(b, eps, wr, wt, m);
}

static double p_max_of(const Bearing *b, double eps, double wr, double wt)
{
    return FILM_THEORIES[b->theory].p_max(b, eps, wr, wt);
}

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

static void force_xy(const double m[4], const Polar *p, double *fx, double *fy)
{
    double fr = m[0] * p->wr + m[1] * p->wt, ft = m[2] * p->wr + m[3] * p->wt;
    *fx = fr * p->cr - ft * p->sr;
    *fy = fr * p->sr + ft * p->cr;
}

/* viscous friction torque on the journal, against omega (films.base.FilmTheory.friction) */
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

/* a bearing from its configuration block (contract.h's BEARING_*); 0 if its theory or region code
 * is unknown */
static int bearing_from(const double *config, double stiffness_step, Bearing *b)
{
    b->radius = config[BEARING_RADIUS]; b->length = config[BEARING_LENGTH];
    b->clearance = config[BEARING_CLEARANCE];
    b->viscosity = config[BEARING_VISCOSITY]; b->contact = config[BEARING_CONTACT_THICKNESS];
    b->theory = (int)config[BEARING_THEORY]; b->region = (int)config[BEARING_REGION];
    b->stiffness_step = stiffness_step;
    b->table.values = NULL;
    return b->theory >= 0 && b->theory < THEORY_COUNT && FILM_THEORIES[b->theory].force_matrix
           && b->region >= REGION_DYNAMIC && b->region <= REGION_REYNOLDS;
}

/* the table of a finite bearing: values (Python's array, kept alive there), dims = n_u, n_alpha, du, dalpha */
static void table_from(const double *values, const double *dims, Table *t)
{
    t->values = values;
    t->n_u = (int)dims[0]; t->n_alpha = (int)dims[1]; t->du = dims[2]; t->dalpha = dims[3];
}
