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

/* the integrals over the arc [a, bb] (films.sommerfeld.film_integrals), with the antiderivatives at its two
 * ends in fa and fb (the long theory's boundary terms use them) */
static void arc_integrals(double eps, double a, double bb, double fa[5], double fb[5], double f[6])
{
    antiderivatives(eps, a, fa);
    antiderivatives(eps, bb, fb);
    for (int i = 0; i < 5; i++) f[i] = fb[i] - fa[i];
    f[5] = f[0] - f[2];
}

/* region "fixed": the film on [0, pi] whatever the journal's motion; 1 if b has it */
static int fixed_arc(const Bearing *b, double *a, double *bb)
{
    if (b->region != REGION_FIXED) return 0;
    *a = 0.0; *bb = PI;
    return 1;
}
