/* cylinder.c: the real-gas cylinder (cylinder.RealGasCylinder): the gas's properties, its flows through
 * the valves and past the piston and its heat, and the trapezoidal step solved by Newton's method on
 * (mass, energy[, an open ideal valve's flow]) inside each evaluation of the system's equations. The
 * lines' gas comes with the inputs (IN_SUCTION_LINE, IN_DISCHARGE_LINE: density, enthalpy, kappa). */
#define LINE_DENSITY 0
#define LINE_ENTHALPY 1
#define LINE_KAPPA 2

/* the cylinder gas's properties at (rho, u): its table's or the ideal gas's; 0 outside (fail set) */
static int gas_state(Kernel *kernel, double rho, double u, GasState *out)
{
    int ok = kernel->cfg.ideal_gas ? ideal_state(&kernel->cfg, rho, u, out) : table_state(&kernel->gas_table, rho, u, out);
    if (!ok) {
        kernel->fail.kind = FAILURE_GAS_RANGE;
        kernel->fail.gas_density = rho;
        kernel->fail.gas_energy = u;
    }
    return ok;
}

/* the rates (suction, discharge, leak flows, their enthalpy flows, heat: CylinderGas' order) of the gas
 * g of density rho in `volume` at the reed lifts and crank speed omega: the reeds' nozzle flows (0 at
 * ideal valves), the leak, the heat (cylinder.RealGasCylinder.flows) */
static void cylinder_flows(const Kernel *kernel, const GasState *g, double rho, double volume, const double *lifts,
                           double omega, double *rates)
{
    const Config *cfg = &kernel->cfg;
    const double *sl = kernel->inputs + IN_SUCTION_LINE, *dl = kernel->inputs + IN_DISCHARGE_LINE;
    double ps = kernel->inputs[IN_SUCTION_PRESSURE], pd = kernel->inputs[IN_DISCHARGE_PRESSURE];
    double p = g->p, h = g->h;
    double m_s = 0.0, m_d = 0.0, h_s = 0.0, h_d = 0.0;
    if (cfg->reeds) {
        double kappa = rho * g->c * g->c / p;
        double suction_area = flow_area(&kernel->valves[0], lifts[0]);
        double discharge_area = flow_area(&kernel->valves[1], lifts[1]);
        if (ps >= p) { m_s = nozzle_flow(cfg, suction_area, ps, sl[LINE_DENSITY], sl[LINE_KAPPA], p); h_s = sl[LINE_ENTHALPY]; }
        else { m_s = -nozzle_flow(cfg, suction_area, p, rho, kappa, ps); h_s = h; }
        if (p >= pd) { m_d = nozzle_flow(cfg, discharge_area, p, rho, kappa, pd); h_d = h; }
        else { m_d = -nozzle_flow(cfg, discharge_area, pd, dl[LINE_DENSITY], dl[LINE_KAPPA], p); h_d = dl[LINE_ENTHALPY]; }
    }
    double m_l, h_l, shell = ps, g_leak = cfg->leak_conductance;
    if (p >= shell) { m_l = g_leak * rho * (p * p - shell * shell) / p; h_l = h; }
    else { m_l = -g_leak * sl[LINE_DENSITY] * (shell * shell - p * p) / shell; h_l = sl[LINE_ENTHALPY]; }
    double heat = 0.0;
    if (!cfg->adiabatic) {
        double bore = cfg->bore;
        double reynolds = rho * 2.0 * cfg->crank_radius * fabs(omega) / PI * bore / g->mu;
        double wall = 2.0 * cfg->piston_area + 4.0 * volume / bore;
        heat = cfg->annand_a * g->conductivity / bore * pow(reynolds, cfg->annand_b) * wall * (cfg->wall_temperature - g->T);
    }
    rates[0] = m_s; rates[1] = m_d; rates[2] = m_l;
    rates[3] = m_s * h_s; rates[4] = m_d * h_d; rates[5] = m_l * h_l; rates[6] = heat;
}

/* the end of a step to time t at (mass, energy): the reeds stepped by the end's pressure, the flows at
 * the end and what went through the valves over the step, the reeds' by the trapezoidal rule or
 * `transfer` (kg) through an open ideal valve (cylinder.RealGasCylinder._end); 0 outside the table */
static int cylinder_end(Kernel *kernel, const CylinderGas *start, double volume, double omega, double t, int mode,
                        double mass, double energy, double transfer, CylinderGas *end)
{
    double h = t - start->time;
    double rho = mass / volume;
    GasState g;
    if (!gas_state(kernel, rho, energy / mass, &g)) return 0;
    double ms[3] = {start->suction_lift, start->suction_lift_rate, start->suction_lift_acceleration};
    double md[3] = {start->discharge_lift, start->discharge_lift_rate, start->discharge_lift_acceleration};
    if (kernel->cfg.reeds) {
        double s0[3] = {ms[0], ms[1], ms[2]}, d0[3] = {md[0], md[1], md[2]};
        valve_step(&kernel->cfg, &kernel->valves[0], s0,
                   valve_force(&kernel->valves[0], kernel->inputs[IN_SUCTION_PRESSURE] - g.p), h, ms);
        valve_step(&kernel->cfg, &kernel->valves[1], d0,
                   valve_force(&kernel->valves[1], g.p - kernel->inputs[IN_DISCHARGE_PRESSURE]), h, md);
    }
    double lifts[2] = {ms[0], md[0]}, r[7];
    cylinder_flows(kernel, &g, rho, volume, lifts, omega, r);
    if (kernel->cfg.reeds) {
        end->suction_step_mass = 0.5 * h * (start->suction_flow + r[0]);
        end->discharge_step_mass = 0.5 * h * (start->discharge_flow + r[1]);
        end->suction_step_energy = 0.5 * h * (start->suction_enthalpy_flow + r[3]);
        end->discharge_step_energy = 0.5 * h * (start->discharge_enthalpy_flow + r[4]);
    } else {   /* an open ideal valve: its transfer, its flows at the end the step's mean */
        double into = mode == VALVES_SUCTION_OPEN ? transfer : 0.0, out = mode == VALVES_DISCHARGE_OPEN ? transfer : 0.0;
        end->suction_step_mass = into;
        end->discharge_step_mass = out;
        end->suction_step_energy = into * kernel->inputs[IN_SUCTION_LINE + LINE_ENTHALPY];
        end->discharge_step_energy = out * (0.5 * (start->enthalpy + g.h));
        r[0] = into / h; r[1] = out / h; r[3] = end->suction_step_energy / h; r[4] = end->discharge_step_energy / h;
    }
    end->time = t; end->mass = mass; end->energy = energy; end->volume = volume;
    end->pressure = g.p; end->temperature = g.T; end->enthalpy = g.h;
    end->suction_lift = ms[0]; end->suction_lift_rate = ms[1]; end->suction_lift_acceleration = ms[2];
    end->discharge_lift = md[0]; end->discharge_lift_rate = md[1]; end->discharge_lift_acceleration = md[2];
    end->valve_mode = mode;
    end->suction_flow = r[0]; end->discharge_flow = r[1]; end->leak_flow = r[2];
    end->suction_enthalpy_flow = r[3]; end->discharge_enthalpy_flow = r[4]; end->leak_enthalpy_flow = r[5];
    end->heat_flow = r[6];
    return 1;
}

static double mass_rate(const CylinderGas *g) { return g->suction_flow - g->discharge_flow - g->leak_flow; }

static double energy_rate(const CylinderGas *g)
{
    return g->suction_enthalpy_flow - g->discharge_enthalpy_flow - g->leak_enthalpy_flow + g->heat_flow;
}

/* the scaled residuals of the mass and energy balances over the step and an open ideal valve's
 * pressure (cylinder.RealGasCylinder._residual) */
static void cylinder_residual(const Kernel *kernel, const CylinderGas *start, const CylinderGas *end, double h,
                              int mode, const double *scales, double *r)
{
    double half = 0.5 * h;
    double work = 0.5 * (start->pressure + end->pressure) * (end->volume - start->volume);
    r[0] = (end->mass - start->mass - (end->suction_step_mass - end->discharge_step_mass)
            + half * (start->leak_flow + end->leak_flow)) / scales[0];
    r[1] = (end->energy - start->energy - (end->suction_step_energy - end->discharge_step_energy)
            + half * (start->leak_enthalpy_flow + end->leak_enthalpy_flow) - half * (start->heat_flow + end->heat_flow)
            + work) / scales[1];
    if (mode != VALVES_CLOSED) {
        double line = kernel->inputs[mode == VALVES_SUCTION_OPEN ? IN_SUCTION_PRESSURE : IN_DISCHARGE_PRESSURE];
        r[2] = end->pressure / line - 1.0;
    }
}

/* x of a x = b, n = 2 or 3, Gaussian elimination with partial pivoting (cylinder._solve_small); 0 if singular */
static int solve_small(int n, double a[3][3], const double *b, double *x)
{
    double m[3][4];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) m[i][j] = a[i][j];
        m[i][n] = b[i];
    }
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++) if (fabs(m[i][k]) > fabs(m[p][k])) p = i;
        if (m[p][k] == 0.0 || !isfinite(m[p][k])) return 0;
        for (int j = 0; j <= n; j++) { double t = m[k][j]; m[k][j] = m[p][j]; m[p][j] = t; }
        for (int i = k + 1; i < n; i++) {
            double f = m[i][k] / m[k][k];
            for (int j = k; j <= n; j++) m[i][j] -= f * m[k][j];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = 0.0;
        for (int j = i + 1; j < n; j++) s += m[i][j] * x[j];
        x[i] = (m[i][n] - s) / m[i][i];
    }
    return 1;
}

static int same_gas(const CylinderGas *a, const CylinderGas *b)
{
    double va[CYL_SIZE], vb[CYL_SIZE];
    cylinder_gas_to(a, va);
    cylinder_gas_to(b, vb);
    for (int i = 0; i < CYL_SIZE; i++) if (va[i] != vb[i]) return 0;
    return 1;
}

/* Newton's method on the step's unknowns at the end t of the step from `start` (cylinder._solve);
 * 0 on failure (outside the table, not converged) */
static int cylinder_solve(Kernel *kernel, const CylinderGas *start, double volume, double omega, double t, int mode,
                          CylinderGas *end)
{
    const Config *cfg = &kernel->cfg;
    double h = t - start->time;
    double m_scale = start->mass, e_scale = fabs(start->energy) + start->pressure * start->volume;
    double scales[2] = {m_scale, e_scale};
    int n = mode == VALVES_CLOSED ? 2 : 3;
    double y[3];
    const CylinderGas *guess = &kernel->guess_end;
    if (kernel->guess_valid && same_gas(&kernel->guess_start, start) && guess->time - start->time == h
        && (int)guess->valve_mode == mode) {
        y[0] = guess->mass / m_scale;
        y[1] = guess->energy / e_scale;
        y[2] = (mode == VALVES_SUCTION_OPEN ? guess->suction_step_mass : guess->discharge_step_mass) / m_scale;
    } else {   /* the explicit Euler step from the start */
        double open_flow = mode == VALVES_SUCTION_OPEN ? start->suction_flow : start->discharge_flow;
        y[0] = (start->mass + h * mass_rate(start)) / m_scale;
        y[1] = (start->energy + h * energy_rate(start) - start->pressure * (volume - start->volume)) / e_scale;
        y[2] = (open_flow > 0.0 ? open_flow : 0.0) * h / m_scale;
    }
    double r[3], jac[3][3], previous = INFINITY, size = INFINITY;
    int have_jacobian = 0;
    if (!cylinder_end(kernel, start, volume, omega, t, mode, y[0] * m_scale, y[1] * e_scale, y[2] * m_scale, end))
        return 0;
    cylinder_residual(kernel, start, end, h, mode, scales, r);
    for (int it = 0; it < cfg->gas_iterations; it++) {
        size = 0.0;
        for (int i = 0; i < n; i++) if (fabs(r[i]) > size) size = fabs(r[i]);
        if (size < cfg->gas_tolerance) {
            kernel->guess_start = *start;
            kernel->guess_end = *end;
            kernel->guess_valid = 1;
            return 1;
        }
        if (!have_jacobian || size > cfg->gas_contraction * previous) {   /* forward differences (cylinder._jacobian) */
            for (int k = 0; k < n; k++) {
                double shifted[3] = {y[0], y[1], y[2]}, rk[3];
                CylinderGas probe;
                shifted[k] += cfg->gas_difference_step;
                if (!cylinder_end(kernel, start, volume, omega, t, mode, shifted[0] * m_scale, shifted[1] * e_scale,
                                  shifted[2] * m_scale, &probe))
                    return 0;
                cylinder_residual(kernel, start, &probe, h, mode, scales, rk);
                for (int i = 0; i < n; i++) jac[i][k] = (rk[i] - r[i]) / cfg->gas_difference_step;
            }
            have_jacobian = 1;
        }
        previous = size;
        double step[3];
        if (!solve_small(n, jac, r, step)) break;
        for (int k = 0; k < n; k++) y[k] -= step[k];
        if (!cylinder_end(kernel, start, volume, omega, t, mode, y[0] * m_scale, y[1] * e_scale, y[2] * m_scale, end))
            return 0;
        cylinder_residual(kernel, start, end, h, mode, scales, r);
    }
    size = 0.0;   /* the last iterate's residual, as Python reports it */
    for (int i = 0; i < n; i++) if (fabs(r[i]) > size) size = fabs(r[i]);
    kernel->fail.kind = FAILURE_GAS_NOT_CONVERGED;
    kernel->fail.change = size;
    return 0;
}

/* the gas at time t, the end of a step from `start`, at `volume` and crank speed omega; ideal valves
 * open and close as cylinder.RealGasCylinder.advance says */
static int cylinder_advance(Kernel *kernel, const CylinderGas *start, double volume, double omega, double t,
                            CylinderGas *end)
{
    if (t - start->time == 0.0) { *end = *start; return 1; }
    if (kernel->cfg.reeds) return cylinder_solve(kernel, start, volume, omega, t, VALVES_CLOSED, end);
    int mode = (int)start->valve_mode;
    if (!cylinder_solve(kernel, start, volume, omega, t, mode, end)) return 0;
    if (mode == VALVES_CLOSED) {
        if (end->pressure > kernel->inputs[IN_DISCHARGE_PRESSURE])
            return cylinder_solve(kernel, start, volume, omega, t, VALVES_DISCHARGE_OPEN, end);
        if (end->pressure < kernel->inputs[IN_SUCTION_PRESSURE])
            return cylinder_solve(kernel, start, volume, omega, t, VALVES_SUCTION_OPEN, end);
    } else if ((mode == VALVES_SUCTION_OPEN ? end->suction_step_mass : end->discharge_step_mass) < 0.0) {
        return cylinder_solve(kernel, start, volume, omega, t, VALVES_CLOSED, end);
    }
    return 1;
}
