/* film_integrals.c: the closed-form Sommerfeld integrals of the film pressure over an arc of the
 * bearing (films.sommerfeld.film_integrals, integrals_from_zero), which the short and the long theory share,
 * and the arc both take in region "fixed". Angles from the line of centres, in the journal's
 * direction of rotation. */
static double sommerfeld_angle(double eps, double phi)
{
    double k = sqrt((1.0 - eps) / (1.0 + eps));
    double half = 0.5 * phi;
    return 2.0 * (atan2(k * sin(half), cos(half)) + TWO_PI * nearbyint(half / TWO_PI));
}

/* the antiderivatives at phi of f / (1 + eps cos phi)^3, f = 1, cos, cos^2, sin, sin cos, into f;
 * unless df is NULL also their d/d(eps) at fixed phi (films.sommerfeld._antiderivative_slopes) */
static void antiderivatives_and_slopes(double eps, double phi, double f[5], double df[5])
{
    double s2 = 1.0 - eps * eps, s = sqrt(s2);
    double c = cos(phi), sn = sin(phi), d = 1.0 + eps * c;
    double g = sommerfeld_angle(eps, phi);
    double sg = s * sn / d, cg = (eps + c) / d, s2g = 2.0 * sg * cg;
    double inv_s5 = 1.0 / (s2 * s2 * s);
    double half = 0.5 * g + 0.25 * s2g;
    double one = g - 2.0 * eps * sg + eps * eps * half;
    double cos1 = (1.0 + eps * eps) * sg - eps * half - eps * g;
    double cos2 = half - 2.0 * eps * sg + eps * eps * g;
    f[0] = inv_s5 * one;
    f[1] = inv_s5 * cos1;
    f[2] = inv_s5 * cos2;
    f[3] = -(c + 0.5 * eps * c * c) / (d * d);
    f[4] = -(c * c) / (2.0 * d * d);
    if (!df) return;
    double dg = -sn / (s * d), dsg = -sn * (eps + c) / (s * d * d), dcg = sn * sn / (d * d);
    double ds2g = 2.0 * (dsg * cg + sg * dcg);
    double dinv_s5 = 5.0 * eps * inv_s5 / s2, dhalf = 0.5 * dg + 0.25 * ds2g;
    double d_one = dg - 2.0 * sg - 2.0 * eps * dsg + 2.0 * eps * half + eps * eps * dhalf;
    double d_cos1 = 2.0 * eps * sg + (1.0 + eps * eps) * dsg - half - eps * dhalf - g - eps * dg;
    double d_cos2 = dhalf - 2.0 * sg - 2.0 * eps * dsg + 2.0 * eps * g + eps * eps * dg;
    double d3 = d * d * d;
    df[0] = dinv_s5 * one + inv_s5 * d_one;
    df[1] = dinv_s5 * cos1 + inv_s5 * d_cos1;
    df[2] = dinv_s5 * cos2 + inv_s5 * d_cos2;
    df[3] = (1.5 * c * c + 0.5 * eps * c * c * c) / d3;
    df[4] = c * c * c / d3;
}

static void antiderivatives(double eps, double phi, double f[5])
{
    antiderivatives_and_slopes(eps, phi, f, NULL);
}

static void integrals_from_zero(double eps, double phi, double f[6])
{
    double d0 = (1.0 + eps) * (1.0 + eps);
    antiderivatives(eps, phi, f);
    f[3] += (1.0 + 0.5 * eps) / d0;
    f[4] += 0.5 / d0;
    f[5] = f[0] - f[2];
}

/* the integrals over the arc [a, bb] (films.sommerfeld.film_integrals), with the antiderivatives at its two
 * ends in fa and fb (the long theory's boundary terms use them) */
static void arc_integrals(double eps, double a, double bb, double fa[5], double fb[5], double f[6])
{
    antiderivatives(eps, a, fa);
    antiderivatives(eps, bb, fb);
    for (int i = 0; i < 5; i++) f[i] = fb[i] - fa[i];
    f[5] = f[0] - f[2];
}

/* arc_integrals and, into dfa, dfb and df, their d/d(eps) at fixed ends (films.sommerfeld.integral_slopes) */
static void arc_integrals_and_slopes(double eps, double a, double bb, double fa[5], double fb[5], double f[6],
                                     double dfa[5], double dfb[5], double df[6])
{
    antiderivatives_and_slopes(eps, a, fa, dfa);
    antiderivatives_and_slopes(eps, bb, fb, dfb);
    for (int i = 0; i < 5; i++) { f[i] = fb[i] - fa[i]; df[i] = dfb[i] - dfa[i]; }
    f[5] = f[0] - f[2];
    df[5] = df[0] - df[2];
}

/* region "fixed": the film on [0, pi] whatever the journal's motion; 1 if b has it */
static int fixed_arc(const Bearing *b, double *a, double *bb)
{
    if (b->region != REGION_FIXED) return 0;
    *a = 0.0; *bb = PI;
    return 1;
}
