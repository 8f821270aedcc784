/* integrator.c: Newmark predictor-corrector with step rejection and growth (integrator.py) and the
 * revolution tracker (results.RevolutionTracker), on the state buffer whose fixed part contract.h
 * lays out (ST_*) and whose arrays X, V, a (n each) and z (nz) follow it. */
#define ST_X(s) ((s) + ST_SIZE)
#define ST_V(s) ((s) + ST_SIZE + kernel->n)
#define ST_A(s) ((s) + ST_SIZE + 2 * kernel->n)
#define ST_Z(s) ((s) + ST_SIZE + 3 * kernel->n)

static int state_size(const Kernel *kernel) { return ST_SIZE + 3 * kernel->n + kernel->nz; }

/* one step of size h from state s into the state `out` (same layout); 1 if converged */
static int try_step(Kernel *kernel, const double *s, double h, double *out)
{
    const Config *cfg = &kernel->cfg;
    int n = kernel->n;
    const double *x = ST_X(s), *v = ST_V(s), *a = ST_A(s);
    int damped = system_on_asperities(kernel, x);   /* StepControl.contact_parameters */
    double beta = damped ? cfg->contact_beta : cfg->newmark_beta;
    double gamma = damped ? cfg->contact_gamma : cfg->newmark_gamma;
    double *xp = kernel->work, *vp = xp + n, *a_k = vp + n, *x_k = a_k + n, *v_k = x_k + n, *a_new = v_k + n;
    double *tan_x = a_new + n, *tan_v = tan_x + n;
    double t1 = s[ST_T] + h;
    kernel->step_time = t1;   /* the real gas's equations solve it to the step's end */
    for (int i = 0; i < n; i++) {
        xp[i] = x[i] + h * v[i] + h * h * (0.5 - beta) * a[i];
        vp[i] = v[i] + h * (1.0 - gamma) * a[i];
    }
    if (cfg->heun != 0.0) {
        for (int i = 0; i < n; i++) { x_k[i] = x[i] + h * v[i]; v_k[i] = v[i] + h * a[i]; }
        if (!equations(kernel, x_k, v_k) || !solve(kernel)) return 0;
        accelerations(kernel, a_k);
    } else {
        memcpy(a_k, a, sizeof(double) * n);
    }
    double bh2 = beta * h * h, gh = gamma * h;
    double ratio = h / cfg->max_step;   /* the corrector's bound, as integrator.py's */
    double limit = cfg->tolerance * (ratio > cfg->short_step_floor ? ratio : cfg->short_step_floor);
    double tan[TAN_SIZE];
    for (int i = 0; i < n; i++) { tan_x[i] = xp[i] + bh2 * a_k[i]; tan_v[i] = vp[i] + gh * a_k[i]; }
    if (!tangents(kernel, tan_x, tan_v, tan)) return 0;
    for (int i = 0; i < n; i++) x_k[i] = xp[i] + bh2 * a_k[i];
    int max_iter = (int)cfg->max_iterations, factored = 0;
    double change = INFINITY, previous = INFINITY;
    double *r = kernel->work + 8 * n + kernel->nz, *dz = r + kernel->nz;
    for (int it = 1; it <= max_iter; it++) {
        for (int i = 0; i < n; i++) v_k[i] = vp[i] + gh * a_k[i];
        /* not contracting on the asperities: the tangent at the iterate (integrator.REFRESH_RATIO) */
        int refresh = change > cfg->refresh_ratio * previous && system_on_asperities(kernel, x_k);
        if (refresh && !tangents(kernel, x_k, v_k, tan)) return 0;
        if (!factored || refresh) {   /* the matrix with the chord, factored */
            if (!equations(kernel, x_k, v_k)) return 0;
            add_chord(kernel, tan, bh2, gh, a_k);
            if (!solve(kernel)) return 0;
            factored = 1;
        } else {   /* that LU corrects the iterate by the system's residual (integrator.py) */
            if (!residual(kernel, x_k, v_k, r) || !resolve(kernel, r, dz)) return 0;
            for (int i = 0; i < kernel->nz; i++) kernel->z[i] += dz[i];
        }
        accelerations(kernel, a_new);
        previous = change;
        change = 0.0;
        for (int i = 0; i < n; i++) {
            double xn = xp[i] + bh2 * a_new[i];
            double d = fabs(xn - x_k[i]) / kernel->scale[i];
            if (d > change || isnan(d)) change = d;
            x_k[i] = xn;
            a_k[i] = a_new[i];
        }
        if (change <= limit) {
            memcpy(out, s, sizeof(double) * ST_SIZE);   /* tracker and counters carried over */
            out[ST_T] = t1;
            out[ST_STEPS] = s[ST_STEPS] + 1;
            out[ST_ITERATIONS] = it;
            memcpy(ST_X(out), x_k, sizeof(double) * n);
            for (int i = 0; i < n; i++) ST_V(out)[i] = vp[i] + gh * a_k[i];
            memcpy(ST_A(out), a_k, sizeof(double) * n);
            z_to_python(kernel, ST_Z(out));
            return 1;
        }
    }
    kernel->fail.kind = FAILURE_NOT_CONVERGED;
    kernel->fail.change = change;
    return 0;
}

/* the step's local error over its bound (integrator.NewmarkIntegrator.error_ratio): the
 * Zienkiewicz-Xie estimate |beta - 1/6| h^2 |a_{n+1} - a_n| per DOF over error_tolerance x scale,
 * the reeds' with their error_scale, from the step's last solve (system.inner_acceleration_change) */
static double error_ratio(const Kernel *kernel, const double *s, const double *next, double h)
{
    const double *a0 = ST_A(s), *a1 = ST_A(next);
    double largest = 0.0;
    for (int i = 0; i < kernel->n; i++) {
        double d = fabs(a1[i] - a0[i]) / kernel->scale[i];
        if (d > largest) largest = d;
    }
    if (kernel->cfg.real_gas && kernel->cfg.reeds && kernel->cylinder_end.time == next[ST_T]) {
        CylinderGas start;
        cylinder_gas_from(s + ST_CYLINDER, &start);
        const CylinderGas *end = &kernel->cylinder_end;
        double ds = fabs(end->suction_lift_acceleration - start.suction_lift_acceleration) / kernel->valves[0].error_scale;
        double dd = fabs(end->discharge_lift_acceleration - start.discharge_lift_acceleration) / kernel->valves[1].error_scale;
        if (ds > largest) largest = ds;
        if (dd > largest) largest = dd;
    }
    return fabs(kernel->cfg.newmark_beta - 1.0 / 6.0) * h * h * largest / kernel->cfg.error_tolerance;
}

/* the factor on h for a local error ratio (integrator.NewmarkIntegrator.step_factor) */
static double step_factor(const Config *cfg, double ratio)
{
    double f = cfg->step_growth;
    if (ratio > 0.0) {
        double g = cfg->safety * pow(ratio, -1.0 / 3.0);   /* as Python's ratio ** (-1 / 3) */
        if (g < cfg->shrink_limit) g = cfg->shrink_limit;
        if (g < f) f = g;
    }
    double levels = cfg->factor_levels;
    return pow(2.0, floor(levels * log2(f)) / levels);   /* the ladder of integrator.FACTOR_LEVELS */
}

/* per-step film and contact extremes, the asperity friction work and the revolution bookkeeping
 * (model.CompressorModel._on_step, results.RevolutionTracker.update) */
static int on_step(Kernel *kernel, double *s, double *rows, int *n_rows)
{
    const double *x = ST_X(s), *v = ST_V(s);
    FilmValues f[2];
    double radius[2];
    double h = s[ST_T] - s[ST_LAST_T];
    Crank crank = crank_of(kernel, x, v);   /* the gas this step ended with, and the totals (system.update_gas) */
    Kinematics kin;
    if (!kinematics(kernel, &crank, &kin, &kernel->fail)) return 0;
    double *totals = s + ST_CYLINDER_TOTALS, p0, v0, p1, v1;
    if (kernel->cfg.real_gas) {
        CylinderGas start, end;
        cylinder_gas_from(s + ST_CYLINDER, &start);
        if (kernel->cylinder_end.time == s[ST_T]) end = kernel->cylinder_end;   /* the step's last solve */
        else if (!cylinder_advance(kernel, &start, cylinder_volume(kernel, kin.xb), v[0], s[ST_T], &end)) return 0;
        totals[TOTAL_SUCTION_MASS] += end.suction_step_mass;   /* the valves' transfers, as the balance took them */
        totals[TOTAL_DISCHARGE_MASS] += end.discharge_step_mass;
        totals[TOTAL_LEAK_MASS] += 0.5 * h * (start.leak_flow + end.leak_flow);
        totals[TOTAL_SUCTION_ENERGY] += end.suction_step_energy;
        totals[TOTAL_DISCHARGE_ENERGY] += end.discharge_step_energy;
        totals[TOTAL_LEAK_ENERGY] += 0.5 * h * (start.leak_enthalpy_flow + end.leak_enthalpy_flow);
        totals[TOTAL_HEAT] += 0.5 * h * (start.heat_flow + end.heat_flow);
        const double *sl = kernel->inputs + IN_SUCTION_LINE, *dl = kernel->inputs + IN_DISCHARGE_LINE;
        totals[TOTAL_ISENTROPIC_WORK] += end.discharge_step_mass * (dl[LINE_ENTHALPY] - sl[LINE_ENTHALPY]);
        totals[TOTAL_SUCTION_DENSITY_TIME] += h * sl[LINE_DENSITY];
        totals[TOTAL_DISCHARGE_PRESSURE_TIME] += h * kernel->inputs[IN_DISCHARGE_PRESSURE];
        p0 = start.pressure; v0 = start.volume; p1 = end.pressure; v1 = end.volume;
        cylinder_gas_to(&end, s + ST_CYLINDER);
        kernel->guess_valid = 0;   /* each step's Newton from its own start (system.forget_guess) */
    } else {
        p0 = s[ST_CYLINDER_GAS]; v0 = s[ST_CYLINDER_GAS + 1];
        gas_after_step(kernel, s + ST_CYLINDER_GAS, cylinder_volume(kernel, kin.xb), -kernel->cfg.piston_area * kin.dxb, h);
        p1 = s[ST_CYLINDER_GAS]; v1 = s[ST_CYLINDER_GAS + 1];
    }
    gas_inputs_from(kernel, s);
    totals[TOTAL_INDICATED_WORK] -= 0.5 * (p0 + p1) * (v1 - v0);
    double power = shaft_torque(kernel, v[0]) * v[0];
    totals[TOTAL_SHAFT_WORK] += 0.5 * h * (s[ST_SHAFT_POWER] + power);
    s[ST_SHAFT_POWER] = power;
    for (int b = 0; b < 2; b++) {
        int i = 1 + JOURNAL_DOF(kernel, b, 0), j = 1 + JOURNAL_DOF(kernel, b, 1);
        if (!film(&kernel->bearings[b], x[i], x[j], v[i], v[j], v[0], 0, &f[b], &kernel->fail)) {
            kernel->fail.bearing = b;
            return 0;
        }
        radius[b] = hypot(x[i], x[j]);
        double power = f[b].contact_friction_torque * v[0];   /* trapezoidal rule over the step */
        s[ST_CONTACT_WORK + b] += 0.5 * h * (s[ST_CONTACT_POWER + b] + power);
        s[ST_CONTACT_POWER + b] = power;
        if (f[b].h_min < s[ST_STEP_H_MIN + b]) s[ST_STEP_H_MIN + b] = f[b].h_min;
        if (f[b].p_max > s[ST_STEP_P_MAX + b]) s[ST_STEP_P_MAX + b] = f[b].p_max;
        if (f[b].contact_pressure > s[ST_STEP_CONTACT_PRESSURE + b]) s[ST_STEP_CONTACT_PRESSURE + b] = f[b].contact_pressure;
        if (f[b].film_parameter < s[ST_STEP_FILM_PARAMETER + b]) s[ST_STEP_FILM_PARAMETER + b] = f[b].film_parameter;
    }
    double t = s[ST_T], theta = x[0];
    double index = floor((theta - s[ST_THETA0]) / TWO_PI);
    if (index > s[ST_REV_INDEX]) {
        double t_prev = s[ST_LAST_T], theta_prev = s[ST_LAST_THETA];
        double fraction = (s[ST_THETA0] + TWO_PI * index - theta_prev) / (theta - theta_prev);
        double t_cross = t_prev + (t - t_prev) * fraction;
        double *row = rows + ROW_SIZE * (*n_rows)++;
        row[ROW_REVOLUTION] = s[ST_REV_INDEX]; row[ROW_T_START] = s[ST_REV_T_START]; row[ROW_T_END] = t_cross;
        row[ROW_MEAN_SPEED] = TWO_PI / (t_cross - s[ST_REV_T_START]);
        for (int b = 0; b < 2; b++) {
            double *extremes = row + (ROW_LOWER_H_MIN - ROW_UPPER_H_MIN) * b;   /* bearing b's */
            double *figures = row + (ROW_LOWER_CONTACT_FORCE_MAX - ROW_UPPER_CONTACT_FORCE_MAX) * b;
            double w0 = s[ST_LAST_WORK + b];
            double work = w0 + (s[ST_CONTACT_WORK + b] - w0) * fraction;
            extremes[ROW_UPPER_H_MIN] = s[ST_REV_H_MIN + b];
            extremes[ROW_UPPER_P_MAX] = s[ST_REV_P_MAX + b];
            extremes[ROW_UPPER_MAX_ORBIT_RADIUS] = s[ST_REV_RADIUS + b];
            figures[ROW_UPPER_CONTACT_FORCE_MAX] = s[ST_REV_CONTACT_FORCE + b];
            figures[ROW_UPPER_FILM_PARAMETER_MIN] = s[ST_REV_FILM_PARAMETER + b];
            figures[ROW_UPPER_CONTACT_WORK] = work - s[ST_REV_WORK_START + b];
            s[ST_REV_H_MIN + b] = INFINITY;
            s[ST_REV_P_MAX + b] = 0.0;
            s[ST_REV_RADIUS + b] = 0.0;
            s[ST_REV_CONTACT_FORCE + b] = 0.0;
            s[ST_REV_FILM_PARAMETER + b] = INFINITY;
            s[ST_REV_WORK_START + b] = work;
        }
        for (int k = 0; k < TOTAL_SIZE; k++) {   /* the totals at the crossing, interpolated as the work */
            double a = s[ST_LAST_TOTALS + k];
            double crossed = a + (totals[k] - a) * fraction;
            row[ROW_SUCTION_MASS + k] = crossed - s[ST_REV_TOTALS_START + k];
            s[ST_REV_TOTALS_START + k] = crossed;
        }
        s[ST_REV_INDEX] = index;
        s[ST_REV_T_START] = t_cross;
    }
    s[ST_LAST_T] = t;
    s[ST_LAST_THETA] = theta;
    for (int b = 0; b < 2; b++) {
        if (f[b].h_min < s[ST_REV_H_MIN + b]) s[ST_REV_H_MIN + b] = f[b].h_min;
        if (f[b].p_max > s[ST_REV_P_MAX + b]) s[ST_REV_P_MAX + b] = f[b].p_max;
        if (radius[b] > s[ST_REV_RADIUS + b]) s[ST_REV_RADIUS + b] = radius[b];
        if (f[b].contact_force > s[ST_REV_CONTACT_FORCE + b]) s[ST_REV_CONTACT_FORCE + b] = f[b].contact_force;
        if (f[b].film_parameter < s[ST_REV_FILM_PARAMETER + b]) s[ST_REV_FILM_PARAMETER + b] = f[b].film_parameter;
        s[ST_LAST_WORK + b] = s[ST_CONTACT_WORK + b];
    }
    memcpy(s + ST_LAST_TOTALS, totals, sizeof(double) * TOTAL_SIZE);
    return 1;
}

/* Integrate the state buffer s in place to t_end (integrator.NewmarkIntegrator.advance).
 * Completed revolutions go to rows (max_rows of ROW_SIZE); when it is full the call returns
 * ADVANCE_ROWS_FULL after a whole step and is to be called again. ADVANCE_FAILED: fail holds the last failure
 * (contract.h's FAIL_*: kind, bearing, eps, film parameter, pressure, limit, change, the time and step of it); the
 * state is left at the last accepted step. */
static int advance(Kernel *kernel, double *s, double t_end, double *rows, int max_rows, int *n_rows, double *fail)
{
    *n_rows = 0;
    int size = state_size(kernel);
    double *next = kernel->next;
    const Config *cfg = &kernel->cfg;
    double t_fail = 0.0, h_fail = 0.0;
    int code = ADVANCE_DONE, after_step = 0;
    memset(&kernel->fail, 0, sizeof(kernel->fail));
    Failure last = {0};
    double tiny = 1e-15 * (fabs(t_end) > 1.0 ? fabs(t_end) : 1.0);
    while (s[ST_T] < t_end - tiny) {
        double h = s[ST_H] < t_end - s[ST_T] ? s[ST_H] : t_end - s[ST_T];
        memset(&kernel->fail, 0, sizeof(kernel->fail));
        if (!try_step(kernel, s, h, next)) {
            last = kernel->fail;
            t_fail = s[ST_T] + h;
            h_fail = h;
            s[ST_H] = 0.5 * h;
            s[ST_REJECTED] += 1.0;
            if (s[ST_H] < cfg->min_step) { code = ADVANCE_FAILED; break; }
            continue;
        }
        int full = h >= s[ST_H] * 0.999, easy = next[ST_ITERATIONS] <= cfg->easy_iterations;   /* full: not cut short by t_end */
        if (cfg->error_tolerance > 0.0 && !system_on_asperities(kernel, ST_X(next))) {   /* integrator.py: not on the asperities */
            double ratio = error_ratio(kernel, s, next, h), factor = step_factor(cfg, ratio);
            if (ratio > 1.0 && h * factor >= cfg->min_step) {   /* the error bound missed: a shorter step */
                s[ST_H] = h * factor;
                s[ST_REJECTED] += 1.0;
                continue;
            }
            if (full && (factor < 1.0 || easy)) next[ST_H] = h * factor < cfg->max_step ? h * factor : cfg->max_step;
        } else if (easy && full) {   /* an easy step: the step grows */
            double grown = s[ST_H] * cfg->step_growth;
            next[ST_H] = grown < cfg->max_step ? grown : cfg->max_step;
        }
        if (!on_step(kernel, next, rows, n_rows)) {
            last = kernel->fail;
            t_fail = next[ST_T];
            h_fail = h;
            after_step = 1;
            code = ADVANCE_FAILED;
            break;
        }
        memcpy(s, next, sizeof(double) * size);
        if (*n_rows >= max_rows) { code = ADVANCE_ROWS_FULL; break; }
    }
    if (code == ADVANCE_FAILED) {
        fail_out(&last, fail);
        fail[FAIL_T] = t_fail;
        fail[FAIL_H] = h_fail;
        fail[FAIL_AFTER_STEP] = after_step;
    }
    return code;
}
