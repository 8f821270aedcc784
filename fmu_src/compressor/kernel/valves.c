/* valves.c: the reed valves' motion with its seat and stopper, and isentropic nozzle flow (valves.py). */
/* the critical pressure ratio of isentropic nozzle flow of exponent kappa (valves.critical_ratio) */
static double critical_ratio(double kappa)
{
    if (fabs(kappa - 1.0) < 1e-9) return exp(-0.5);
    return pow(2.0 / (kappa + 1.0), kappa / (kappa - 1.0));
}

/* psi^2 of the pressure ratio r (valves._flow_function) */
static double flow_function(double ratio, double kappa)
{
    if (fabs(kappa - 1.0) < 1e-9) return -2.0 * ratio * ratio * log(ratio);
    return 2.0 * kappa / (kappa - 1.0) * (pow(ratio, 2.0 / kappa) - pow(ratio, (kappa + 1.0) / kappa));
}

/* mass flow (kg/s, >= 0) through area (m^2) from (p_up, rho_up, kappa) to p_down (valves.nozzle_flow) */
static double nozzle_flow(const Config *cfg, double area, double p_up, double rho_up, double kappa, double p_down)
{
    if (area <= 0.0 || p_down >= p_up) return 0.0;
    double range = cfg->nozzle_linear_range, bound = range * p_up;
    if (p_up - p_down < bound) {
        double at_bound = area * sqrt(flow_function(1.0 - range, kappa) * p_up * rho_up);
        return at_bound * (p_up - p_down) / bound;
    }
    double ratio = p_down / p_up, critical = critical_ratio(kappa);
    if (critical > ratio) ratio = critical;
    return area * sqrt(flow_function(ratio, kappa) * p_up * rho_up);
}

/* effective flow area (m^2) at `lift` (m) (valves.ReedValve.flow_area) */
static double flow_area(const Valve *valve, double lift)
{
    double curtain = PI * valve->port_diameter * lift;
    return valve->flow_coefficient * (valve->port_area < curtain ? valve->port_area : curtain);
}

/* the gas force (N) of a pressure difference (Pa) in the opening direction (valves.ReedValve.force) */
static double valve_force(const Valve *valve, double dp)
{
    return valve->force_coefficient * valve->port_area * dp;
}

/* the reed's motion m[3] = (lift, rate, acceleration) after a step of h (s) from m0 under the force at
 * the step's end, with the seat and the stopper's impact law (valves.ReedValve.step) */
static void valve_step(const Config *cfg, const Valve *valve, const double *m0, double force, double h, double *m)
{
    double beta = cfg->valve_beta, gamma = cfg->valve_gamma;
    double x0 = m0[0], v0 = m0[1], a0 = m0[2];
    double k = valve->stiffness, c = valve->damping;
    double xp = x0 + h * v0 + h * h * (0.5 - beta) * a0;
    double vp = v0 + h * (1.0 - gamma) * a0;
    double a = (force - k * xp - c * vp) / (valve->mass + gamma * h * c + beta * h * h * k);
    double x = xp + beta * h * h * a, v = vp + gamma * h * a;
    double bound;
    int arriving;
    if (x <= 0.0) { bound = 0.0; arriving = x0 > 0.0; }
    else if (x >= valve->max_lift) { bound = valve->max_lift; arriving = x0 < valve->max_lift; }
    else { m[0] = x; m[1] = v; m[2] = a; return; }
    if (!arriving) { m[0] = bound; m[1] = 0.0; m[2] = 0.0; return; }
    double squared = v0 * v0 + (a0 + a) * (bound - x0);   /* the velocity it meets the bound with */
    double impact = sqrt(squared > 0.0 ? squared : 0.0);
    v = valve->restitution * impact * (bound == 0.0 ? 1.0 : -1.0);
    m[0] = bound; m[1] = v; m[2] = (force - k * bound - c * v) / valve->mass;
}
