/* films.c: what every film theory shares (bearings.JournalBearing): the journal state in the film's
 * frame, the force from a theory's force matrix with the asperity contact (contact.c), the friction
 * torque, the stiffness and damping, the film extremes; and the table of theories, selected by a bearing's theory code (contract.h's
 * THEORY_*, kernel_contract.THEORY_CODES). A theory is one file with a force matrix and a peak
 * pressure; adding one is a line in FILM_THEORIES. */
typedef struct {
    /* the 2x2 matrix B (brr, brt, btr, btt) with (F_r, F_t) = B (W_r, W_t), N s/m */
    void (*force_matrix)(const Bearing *b, double eps, double wr, double wt, double m[4]);
    /* the peak film pressure, Pa (>= 0) */
    double (*p_max)(const Bearing *b, double eps, double wr, double wt);
    /* B into m and dB/d(eps) at fixed W into dm (FilmTheory.force_matrix_slope); NULL: the stiffness
     * by forward differences */
    void (*force_tangent)(const Bearing *b, double eps, double wr, double wt, double m[4], double dm[4]);
} FilmTheory;

static const FilmTheory FILM_THEORIES[] = {
    [THEORY_SHORT] = {short_force_matrix, short_p_max, short_force_tangent},
    [THEORY_LONG] = {long_force_matrix, long_p_max, long_force_tangent},
    [THEORY_FINITE] = {finite_force_matrix, finite_p_max, NULL},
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
    double e = sqrt(x * x + y * y);   /* not hypot: no overflow at these scales, and 3x cheaper */
    p->eps = e / b->clearance;
    if (p->eps >= 1.0 && b->surface_roughness == 0.0) {
        fail->kind = FAILURE_ECCENTRICITY; fail->eps = p->eps;
        return 0;
    }
    p->eps_film = p->eps < b->eccentricity_limit ? p->eps : b->eccentricity_limit;
    p->cr = e > 0.0 ? x / e : 1.0; p->sr = e > 0.0 ? y / e : 0.0;   /* the attitude's cosine and sine */
    double wx = vx + 0.5 * omega * y, wy = vy - 0.5 * omega * x;
    p->wr = wx * p->cr + wy * p->sr;
    p->wt = -wx * p->sr + wy * p->cr;
    return 1;
}

/* the force (fx, fy) of the film's matrix m and the contact force magnitude w (toward the centre) */
static void force_xy(const double m[4], const Polar *p, double w, double *fx, double *fy)
{
    double fr = m[0] * p->wr + m[1] * p->wt - w, ft = m[2] * p->wr + m[3] * p->wt;
    *fx = fr * p->cr - ft * p->sr;
    *fy = fr * p->sr + ft * p->cr;
}

/* friction torque on the journal, against omega (films.base.FilmTheory.friction plus the
 * asperities', bearings.JournalBearing._friction); the asperities' share into *asperity unless NULL */
static double friction_torque(const Bearing *b, const Polar *p, const double m[4], const Contact *c,
                              double omega, double *asperity)
{
    double eps = p->eps_film;
    double couette = TWO_PI * b->viscosity * omega * (b->radius * b->radius * b->radius) * b->length
                     / (b->clearance * sqrt(1.0 - eps * eps));
    double film = couette + 0.5 * eps * b->clearance * (m[2] * p->wr + m[3] * p->wt);
    double contact = c->normal != 0.0 || c->area != 0.0 ? contact_friction(b, c, omega, NULL) : 0.0;
    if (asperity) *asperity = contact;
    return film + contact;
}

/* film + contact force and, unless torque is NULL, friction torque (bearings.JournalBearing.loads) */
static int bearing_loads(const Bearing *b, double x, double y, double vx, double vy, double omega,
                         double *fx, double *fy, double *torque, Failure *fail)
{
    Polar p;
    Contact c;
    double m[4];
    if (!polar(b, x, y, vx, vy, omega, &p, fail) || !contact_state(b, p.eps, &c, fail)) return 0;
    force_matrix(b, p.eps_film, p.wr, p.wt, m);
    force_xy(m, &p, c.force, fx, fy);
    if (torque) *torque = friction_torque(b, &p, m, &c, omega, NULL);
    return 1;
}

/* the film force alone (bearings.JournalBearing._film_force) */
static int film_force(const Bearing *b, double x, double y, double vx, double vy, double omega,
                      double *fx, double *fy, Failure *fail)
{
    Polar p;
    double m[4];
    if (!polar(b, x, y, vx, vy, omega, &p, fail)) return 0;
    force_matrix(b, p.eps_film, p.wr, p.wt, m);
    force_xy(m, &p, 0.0, fx, fy);
    return 1;
}

/* stiffness K = -dF/dr and damping C = -dF/dv, row-major 2x2 (bearings.JournalBearing.jacobian): the
 * film's K in closed form where the theory has force_tangent and the journal is off the centre, else
 * by forward differences; the contact's exact */
static int bearing_jacobian(const Bearing *b, double x, double y, double vx, double vy, double omega,
                            double k[4], double c[4], Failure *fail)
{
    Polar p;
    Contact ct;
    double m[4], dm[4];
    if (!polar(b, x, y, vx, vy, omega, &p, fail)) return 0;
    const FilmTheory *theory = &FILM_THEORIES[b->theory];
    int exact = theory->force_tangent != NULL && p.eps > 0.0;
    if (exact) theory->force_tangent(b, p.eps_film, p.wr, p.wt, m, dm);
    else force_matrix(b, p.eps_film, p.wr, p.wt, m);
    double cr = p.cr, sr = p.sr, brr = m[0], brt = m[1], btr = m[2], btt = m[3];
    /* G = R B R^T = dF/dv */
    double g00 = cr * cr * brr - cr * sr * (brt + btr) + sr * sr * btt;
    double g01 = cr * sr * (brr - btt) + cr * cr * brt - sr * sr * btr;
    double g10 = cr * sr * (brr - btt) + cr * cr * btr - sr * sr * brt;
    double g11 = sr * sr * brr + cr * sr * (brt + btr) + cr * cr * btt;
    c[0] = -g00; c[1] = -g01; c[2] = -g10; c[3] = -g11;
    if (exact) {
        /* dF/datt = R (J F_p - B J W_p), dF/deps = R (dB/deps) W_p, W's -(omega/2) z x r */
        double fr = brr * p.wr + brt * p.wt, ft = btr * p.wr + btt * p.wt;
        double tr = -ft + brr * p.wt - brt * p.wr, tt = fr + btr * p.wt - btt * p.wr;
        double turn_x = tr * cr - tt * sr, turn_y = tr * sr + tt * cr;
        double held = p.eps_film == p.eps ? 1.0 : 0.0;   /* beyond the limit B stays */
        double rr = held * (dm[0] * p.wr + dm[1] * p.wt), rt = held * (dm[2] * p.wr + dm[3] * p.wt);
        double radial_x = rr * cr - rt * sr, radial_y = rr * sr + rt * cr;
        double r = p.eps * b->clearance, half = 0.5 * omega;
        k[0] = -(-turn_x * sr / r + radial_x * cr / b->clearance - half * g01);
        k[1] = -(turn_x * cr / r + radial_x * sr / b->clearance + half * g00);
        k[2] = -(-turn_y * sr / r + radial_y * cr / b->clearance - half * g11);
        k[3] = -(turn_y * cr / r + radial_y * sr / b->clearance + half * g10);
    } else {
        double f0x, f0y, step = b->stiffness_step * b->clearance;
        force_xy(m, &p, 0.0, &f0x, &f0y);
        for (int j = 0; j < 2; j++) {
            double fx, fy;
            if (!film_force(b, x + (j == 0 ? step : 0.0), y + (j == 1 ? step : 0.0), vx, vy, omega,
                            &fx, &fy, fail)) return 0;
            k[j] = -(fx - f0x) / step;
            k[2 + j] = -(fy - f0y) / step;
        }
    }
    if (!contact_state(b, p.eps, &ct, fail)) return 0;
    if (ct.force != 0.0) {
        double radial = ct.stiffness, tangential = ct.force / (p.eps * b->clearance);
        k[0] += radial * cr * cr + tangential * sr * sr;
        k[1] += (radial - tangential) * cr * sr;
        k[2] += (radial - tangential) * cr * sr;
        k[3] += radial * sr * sr + tangential * cr * cr;
    }
    return 1;
}

/* whether the asperities touch at the journal position (x, y): h_min < t_high sigma
 * (bearings.JournalBearing.on_asperities) */
static int on_asperities(const Bearing *b, double x, double y)
{
    return b->surface_roughness != 0.0 && b->clearance - hypot(x, y) < b->contact_table->t_high * b->surface_roughness;
}

/* slopes of the asperity friction torque in omega and in the journal position x, y into s
 * (bearings.JournalBearing.friction_slopes) */
static int friction_slopes(const Bearing *b, double x, double y, double omega, double s[3], Failure *fail)
{
    Contact c;
    double r = hypot(x, y), slopes[2];
    s[0] = s[1] = s[2] = 0.0;
    if (!contact_state(b, r / b->clearance, &c, fail)) return 0;
    if (c.normal != 0.0 || c.area != 0.0) {
        contact_friction(b, &c, omega, slopes);
        s[0] = slopes[0];
        s[1] = slopes[1] * x / r;
        s[2] = slopes[1] * y / r;
    }
    return 1;
}

/* the film values at a journal state (bearings.JournalBearing.film) into *f; with forces = 0 all
 * but the forces and the friction torque (left NaN) */
static int film(const Bearing *b, double x, double y, double vx, double vy, double omega, int forces,
                FilmValues *f, Failure *fail)
{
    Polar p;
    Contact c;
    film_values_unset(f);
    if (!polar(b, x, y, vx, vy, omega, &p, fail) || !contact_state(b, p.eps, &c, fail)) return 0;
    double m[4], asperity = 0.0;
    if (forces) {
        force_matrix(b, p.eps_film, p.wr, p.wt, m);
        force_xy(m, &p, c.force, &f->force_x, &f->force_y);
        f->friction_torque = friction_torque(b, &p, m, &c, omega, &asperity);
    } else if (c.normal != 0.0 || c.area != 0.0) {
        asperity = contact_friction(b, &c, omega, NULL);
    }
    f->eccentricity = p.eps;
    f->h_min = b->clearance * (1.0 - p.eps);
    f->p_max = p_max_of(b, p.eps_film, p.wr, p.wt);
    f->contact_force = c.force;
    f->contact_pressure = c.pressure_max;
    f->film_parameter = c.film_parameter;
    f->contact_friction_torque = asperity;
    return 1;
}

/* a bearing from its configuration block (contract.h's BEARING_*) and the contact table; 0 if its
 * theory or region code is unknown */
static int bearing_from(const double *values, const ContactTable *contact_table, Bearing *out)
{
    BEARING_FIELDS(UNPACK, UNPACK_ARRAY)
    out->table.values = NULL;
    out->contact_table = contact_table;
    out->cache = NULL;
    return out->theory >= 0 && out->theory < THEORY_COUNT && FILM_THEORIES[out->theory].force_matrix
           && out->region >= REGION_DYNAMIC && out->region <= REGION_REYNOLDS
           && (out->surface_roughness == 0.0 || contact_table != NULL);
}

/* the Greenwood-Tripp table from Python's array (kernel_contract.CONTACT_TABLE), kept alive there */
static void contact_table_from(const double *values, ContactTable *g)
{
    g->count = (int)values[CONTACT_TABLE_COUNT]; g->points = (int)values[CONTACT_TABLE_POINTS];
    g->t_low = values[CONTACT_TABLE_T_LOW]; g->t_step = values[CONTACT_TABLE_T_STEP];
    g->t_high = values[CONTACT_TABLE_T_HIGH];
    g->nodes = values + CONTACT_TABLE_SIZE; g->weights = g->nodes + g->points;
    g->log_value = g->weights + g->points; g->log_slope = g->log_value + g->count;
    g->at_high = exp(g->log_value[(int)lround((g->t_high - g->t_low) / g->t_step)]);
}

/* the table of a finite bearing: values (Python's array, kept alive there), dims = n_u, n_alpha, du, dalpha */
static void table_from(const double *values, const double *dims, Table *t)
{
    t->values = values;
    t->n_u = (int)dims[0]; t->n_alpha = (int)dims[1]; t->du = dims[2]; t->dalpha = dims[3];
}
