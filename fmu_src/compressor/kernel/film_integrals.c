/* film_integrals.c: the closed-form Sommerfeld integrals of the film pressure over an arc of the
 * bearing (films.sommerfeld.film_integrals, integrals_from_zero), which the short and the long theory share,
 * and the arc both take in region "fixed". Angles from the line of centres, in the journal's
 * direction of rotation. */
/* cos phi, sin phi and the continuous Sommerfeld variable gamma(phi),
 * tan(gamma/2) = sqrt((1-eps)/(1+eps)) tan(phi/2), from one cosine and sine of phi/2 (films.sommerfeld._angle) */
static void sommerfeld_angle(double eps, double phi, double *c, double *sn, double *g)
{
    double k = sqrt((1.0 - eps) / (1.0 + eps));
    double half = 0.5 * phi, ch = cos(half), sh = sin(half);
    *g = 2.0 * (atan2(k * sh, ch) + TWO_PI * nearbyint(half / TWO_PI));
    *c = (ch - sh) * (ch + sh);
    *sn = 2.0 * sh * ch;
}

/* the antiderivatives of f / (1 + eps cos phi)^3, f = 1, cos, cos^2, sin, sin cos, at the angle of
 * cosine c and sine sn whose Sommerfeld angle is g, into f (films.sommerfeld._terms); unless df is
 * NULL also their d/d(eps) at fixed angle (films.sommerfeld._slope_terms) */
static void antiderivative_terms(double eps, double c, double sn, double g, double f[5], double df[5])
{
    double s2 = 1.0 - eps * eps, s = sqrt(s2), d = 1.0 + eps * c;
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

/* antiderivative_terms at the angle phi */
static void antiderivatives_and_slopes(double eps, double phi, double f[5], double df[5])
{
    double c, sn, g;
    sommerfeld_angle(eps, phi, &c, &sn, &g);
    antiderivative_terms(eps, c, sn, g, f, df);
}

static void antiderivatives(double eps, double phi, double f[5])
{
    antiderivatives_and_slopes(eps, phi, f, NULL);
}

/* the integrals over the half turn [a, a + pi] from a's cosine ca and sine sa, into f, and unless df
 * is NULL their d/d(eps) (films.sommerfeld.half_turn_integrals, half_turn_slopes): the end's cosine
 * and sine are -ca, -sa, and the Sommerfeld angle gains 2 atan2(s, -eps sin a) over the arc */
static void half_turn_integrals(double eps, double ca, double sa, double f[6], double df[6])
{
    double gain = 2.0 * atan2(sqrt(1.0 - eps * eps), -eps * sa);
    double fa[5], fb[5], dfa[5], dfb[5];
    antiderivative_terms(eps, ca, sa, 0.0, fa, df ? dfa : NULL);
    antiderivative_terms(eps, -ca, -sa, gain, fb, df ? dfb : NULL);
    for (int i = 0; i < 5; i++) f[i] = fb[i] - fa[i];
    f[5] = f[0] - f[2];
    if (!df) return;
    for (int i = 0; i < 5; i++) df[i] = dfb[i] - dfa[i];
    df[5] = df[0] - df[2];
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
