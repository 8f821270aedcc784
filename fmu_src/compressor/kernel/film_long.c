/* film_long.c: the long-bearing film theory (films/long.py, model "long"; Sommerfeld): no flow
 * along the bearing; the film carries pressure on the arc where the Sommerfeld pressure is positive
 * (region "dynamic", its end found to 1e-14 of the pressure) or on [0, pi] ("fixed"); forces in
 * closed form with the boundary terms of the arc's ends. Theory code THEORY_LONG. */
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

static void long_arc(const Bearing *b, double eps, double wr, double wt, double *a, double *bb)
{
    if (fixed_arc(b, a, bb)) return;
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

/* the sines and cosines of the arc's ends a, bb: sc = (sin a, cos a, sin bb, cos bb) */
static void arc_ends(double a, double bb, double sc[4])
{
    sc[0] = sin(a); sc[1] = cos(a); sc[2] = sin(bb); sc[3] = cos(bb);
}

/* 2x2 matrix B (brr, brt, btr, btt) with (F_r, F_t) = B (W_r, W_t), N s/m, on the arc [a, bb] (its ends'
 * sines and cosines sc, arc_ends) with the antiderivatives fa, fb at its ends and the integrals f over it */
static void long_matrix(const Bearing *b, double eps, double a, double bb, const double sc[4], const double fa[5],
                        const double fb[5], const double f[6], double m[4])
{
    double cos1 = f[1], cos2 = f[2], sin1 = f[3], sincos = f[4], sin2 = f[5];
    double kk = long_constant(b), kappa = 3.0 * eps / (2.0 + eps * eps), rl = b->radius * b->length;
    double pa[2], pb[2];
    long_boundary(eps, kk, kappa, a, fa, pa);
    long_boundary(eps, kk, kappa, bb, fb, pb);
    double sa = sc[0], ca = sc[1], sb = sc[2], cb = sc[3];
    m[0] = rl * ((pb[0] * sb - pa[0] * sa) - kk * sin2);
    m[1] = rl * ((pb[1] * sb - pa[1] * sa) - kk * (-sincos - kappa * sin1));
    m[2] = rl * (-(pb[0] * cb - pa[0] * ca) + kk * sincos);
    m[3] = rl * (-(pb[1] * cb - pa[1] * ca) + kk * (-cos2 - kappa * cos1));
}

static void long_force_matrix(const Bearing *b, double eps, double wr, double wt, double m[4])
{
    double a, bb, fa[5], fb[5], f[6], sc[4];
    long_arc(b, eps, wr, wt, &a, &bb);
    arc_integrals(eps, a, bb, fa, fb, f);
    arc_ends(a, bb, sc);
    long_matrix(b, eps, a, bb, sc, fa, fb, f, m);
}

/* d/d(eps) of long_boundary at fixed phi, from the antiderivatives f and their slopes df there */
static void long_boundary_slope(double eps, double kk, double kappa, double d_kappa, double phi,
                                const double f[5], const double df[5], double out[2])
{
    if (phi == 0.0) { out[0] = out[1] = 0.0; return; }
    out[0] = kk * (df[3] - (1.5 + 0.5 * eps) / pow(1.0 + eps, 3.0));
    out[1] = -kk * (df[1] + d_kappa * f[0] + kappa * df[0]);
}

/* the force matrix into m and its d/d(eps) at fixed arc ends into dm (films/long.py's
 * force_matrix_slope: the ends carry zero pressure or are fixed) */
static void long_force_tangent(const Bearing *b, double eps, double wr, double wt, double m[4], double dm[4])
{
    double a, bb, fa[5], fb[5], f[6], dfa[5], dfb[5], df[6], sc[4];
    long_arc(b, eps, wr, wt, &a, &bb);
    arc_integrals_and_slopes(eps, a, bb, fa, fb, f, dfa, dfb, df);
    arc_ends(a, bb, sc);
    long_matrix(b, eps, a, bb, sc, fa, fb, f, m);
    double kk = long_constant(b), kappa = 3.0 * eps / (2.0 + eps * eps), rl = b->radius * b->length;
    double d_kappa = (6.0 - 3.0 * eps * eps) / pow(2.0 + eps * eps, 2.0);
    double pa[2], pb[2];
    long_boundary_slope(eps, kk, kappa, d_kappa, a, fa, dfa, pa);
    long_boundary_slope(eps, kk, kappa, d_kappa, bb, fb, dfb, pb);
    double sa = sc[0], ca = sc[1], sb = sc[2], cb = sc[3];
    dm[0] = rl * ((pb[0] * sb - pa[0] * sa) - kk * df[5]);
    dm[1] = rl * ((pb[1] * sb - pa[1] * sa) - kk * (-df[4] - d_kappa * f[3] - kappa * df[3]));
    dm[2] = rl * (-(pb[0] * cb - pa[0] * ca) + kk * df[4]);
    dm[3] = rl * (-(pb[1] * cb - pa[1] * ca) + kk * (-df[2] - d_kappa * f[1] - kappa * df[1]));
}

/* the peak film pressure (Pa): the largest at the arc's ends and the pressure's extremes on it */
static double long_p_max(const Bearing *b, double eps, double wr, double wt)
{
    double a, bb;
    long_arc(b, eps, wr, wt, &a, &bb);
    if (bb - a <= 0.0) return 0.0;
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
