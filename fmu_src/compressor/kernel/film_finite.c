/* film_finite.c: the finite-bearing film theory (films/finite.py and film_tables.py, model "finite"):
 * the 2-D Reynolds equation solved in Python (reynolds.py) for dimensionless impedance tables,
 * handed to the kernel by cf_set_table and interpolated here (bicubic in u = -ln(1 - eps) and the
 * direction alpha of the squeeze-whirl velocity). Theory code THEORY_FINITE. */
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

/* B = dF/dW of the tabulated finite film (films.finite.FiniteFilm.force_matrix) */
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

/* the peak film pressure (Pa), from the tabulated dimensionless peak */
static double finite_p_max(const Bearing *b, double eps, double wr, double wt)
{
    double v;
    table_eval(&b->table, eps, atan2(wt, wr), 2, 1, &v, NULL);
    double p = 12.0 * b->viscosity * b->radius * b->radius / (b->clearance * b->clearance * b->clearance)
               * hypot(wr, wt) * v;
    return p > 0.0 ? p : 0.0;
}
