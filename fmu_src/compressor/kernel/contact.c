/* contact.c: the asperity contact of a bearing's rough surfaces (asperity.py, Greenwood-Tripp):
 * the nominal contact pressure K E' (F_5/2(h / sigma) - F_5/2(t_high)) from the table Python computes (ln F_5/2 and
 * its slope, cubic Hermite), integrated over the contact arc by Gauss-Legendre into the radial
 * force, the normal load (the pressure over the contact area), their slopes and the real contact
 * area; the regularised boundary friction on the normal load; seizure. */

/* F_5/2(t) and its slope into *slope, for t_low <= t < t_high (0 beyond t_high) */
static double f52(const ContactTable *g, double t, double *slope)
{
    if (t >= g->t_high) { *slope = 0.0; return 0.0; }
    double x = (t - g->t_low) / g->t_step;
    int k = (int)x;
    if (k < 0) k = 0;
    if (k > g->count - 2) k = g->count - 2;
    double s = x - k, s2 = s * s, s3 = s2 * s;
    double g0 = g->log_value[k], g1 = g->log_value[k + 1];
    double d0 = g->log_slope[k] * g->t_step, d1 = g->log_slope[k + 1] * g->t_step;
    double lg = (2.0 * s3 - 3.0 * s2 + 1.0) * g0 + (s3 - 2.0 * s2 + s) * d0 + (3.0 * s2 - 2.0 * s3) * g1 + (s3 - s2) * d1;
    double dg = ((6.0 * s2 - 6.0 * s) * (g0 - g1) + (3.0 * s2 - 4.0 * s + 1.0) * d0 + (3.0 * s2 - 2.0 * s) * d1)
                / g->t_step;
    double value = exp(lg);
    *slope = value * dg;
    return value;
}

/* F_1(t) = phi(t) - t Q(t), = -dF_2/dt / 2 */
static double f1(double t)
{
    return exp(-0.5 * t * t) / sqrt(TWO_PI) - t * 0.5 * erfc(t / sqrt(2.0));
}

/* F_2(t) = (1 + t^2) Q(t) - t phi(t) */
static double f2(double t)
{
    return (1.0 + t * t) * 0.5 * erfc(t / sqrt(2.0)) - t * exp(-0.5 * t * t) / sqrt(TWO_PI);
}

/* the contact at eccentricity ratio eps (asperity.AsperityContact.state): 1, or 0 with a
 * FAILURE_SEIZURE in *fail */
static int contact_state(const Bearing *b, double eps, Contact *c, Failure *fail)
{
    if (b->cache && b->cache->valid && b->cache->eps == eps) { *c = b->cache->contact; return 1; }
    memset(c, 0, sizeof(*c));
    c->film_parameter = INFINITY;
    if (b->surface_roughness == 0.0) return 1;
    const ContactTable *g = b->contact_table;
    double ratio = b->clearance / b->surface_roughness;
    double t_min = ratio * (1.0 - eps), slope;
    c->film_parameter = t_min;
    if (t_min >= g->t_high) return 1;
    double p_peak = t_min < g->t_low ? INFINITY : b->pressure_scale * (f52(g, t_min, &slope) - g->at_high);
    if (p_peak >= b->seizure_pressure) {
        fail->kind = FAILURE_SEIZURE; fail->eps = eps; fail->film_parameter = t_min;
        fail->pressure = p_peak; fail->limit = b->seizure_pressure;
        return 0;
    }
    double edge = (1.0 - g->t_high / ratio) / eps;
    double arc = edge > -1.0 ? acos(edge) : PI;
    double force = 0.0, stiff = 0.0, normal = 0.0, normal_slope = 0.0, area = 0.0, area_slope = 0.0;
    for (int k = 0; k < g->points; k++) {
        double cs = cos(arc * g->nodes[k]), w = g->weights[k];
        double t = ratio * (1.0 - eps * cs), df;
        double f = f52(g, t, &df);
        force += w * (f - g->at_high) * cs;
        stiff += w * df * cs * cs;
        normal += w * (f - g->at_high);
        normal_slope += w * df * cs;
        if (b->boundary_shear_strength != 0.0) {
            area += w * f2(t);
            area_slope += w * 2.0 * f1(t) * cs;
        }
    }
    double surface = 2.0 * b->radius * b->length * arc, scale = surface * b->pressure_scale;
    c->force = scale * force;
    c->stiffness = -scale * stiff / b->surface_roughness;
    c->normal = scale * normal;
    c->normal_slope = -scale * normal_slope / b->surface_roughness;
    c->area = surface * b->area_scale * area;
    c->area_slope = surface * b->area_scale * area_slope / b->surface_roughness;
    c->pressure_max = p_peak;
    if (b->cache) { b->cache->eps = eps; b->cache->contact = *c; b->cache->valid = 1; }
    return 1;
}

/* asperity friction torque on the journal (N m, against omega) and, unless slopes is NULL, its
 * slopes in omega (N m s) and in the eccentricity (N m / m) (asperity.AsperityContact.friction) */
static double contact_friction(const Bearing *b, const Contact *c, double omega, double slopes[2])
{
    double load = b->boundary_friction * c->normal + b->boundary_shear_strength * c->area;
    double ws = b->friction_slip_speed / b->radius, root = sqrt(omega * omega + ws * ws), sign = omega / root;
    if (slopes) {
        slopes[0] = b->radius * load * ws * ws / (root * root * root);
        slopes[1] = b->radius * (b->boundary_friction * c->normal_slope + b->boundary_shear_strength * c->area_slope) * sign;
    }
    return b->radius * load * sign;
}
