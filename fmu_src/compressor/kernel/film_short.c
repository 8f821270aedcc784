/* film_short.c: the short-bearing film theory (films/short.py, model "short"; Ocvirk): the pressure
 * is parabolic along the bearing, positive on the half of the film where it converges (region
 * "dynamic") or on [0, pi] ("fixed"); forces in closed form. Theory code THEORY_SHORT. */
static void short_arc(const Bearing *b, double wr, double wt, double *a, double *bb)
{
    if (fixed_arc(b, a, bb)) return;
    *a = atan2(wt, wr) + 0.5 * PI;
    *bb = *a + PI;
}

/* the cosine and sine of the region's start a (films/short.py's start): a half turn, from
 * a = atan2(W_t, W_r) + pi/2 in region "dynamic" */
static void short_start(const Bearing *b, double wr, double wt, double *ca, double *sa)
{
    if (b->region == REGION_FIXED) { *ca = 1.0; *sa = 0.0; return; }
    double w = sqrt(wr * wr + wt * wt);
    if (w > 0.0) { *ca = -wt / w; *sa = wr / w; } else { *ca = 0.0; *sa = 1.0; }
}

/* B (brr, brt, btr, btt) with (F_r, F_t) = B (W_r, W_t), N s/m, into m, and unless dm is NULL its
 * d/d(eps) at fixed W (films/short.py's force_matrix_slope) */
static void short_matrices(const Bearing *b, double eps, double wr, double wt, double m[4], double *dm)
{
    double ca, sa, f[6], df[6];
    short_start(b, wr, wt, &ca, &sa);
    half_turn_integrals(eps, ca, sa, f, dm ? df : NULL);
    double k = -b->viscosity * b->radius * b->length * b->length * b->length
               / (b->clearance * b->clearance * b->clearance);
    m[0] = k * f[2]; m[1] = k * f[4]; m[2] = k * f[4]; m[3] = k * f[5];
    if (dm) { dm[0] = k * df[2]; dm[1] = k * df[4]; dm[2] = k * df[4]; dm[3] = k * df[5]; }
}

static void short_force_matrix(const Bearing *b, double eps, double wr, double wt, double m[4])
{
    short_matrices(b, eps, wr, wt, m, NULL);
}

static void short_force_tangent(const Bearing *b, double eps, double wr, double wt, double m[4], double dm[4])
{
    short_matrices(b, eps, wr, wt, m, dm);
}

/* the peak film pressure (Pa): the largest of 9 samples of the arc, refined by Newton */
static double short_p_max(const Bearing *b, double eps, double wr, double wt)
{
    double a, bb;
    short_arc(b, wr, wt, &a, &bb);
    if (bb - a <= 0.0) return 0.0;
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
