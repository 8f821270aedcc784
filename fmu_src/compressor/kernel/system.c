/* system.c: the coupled matrix system of mechanism, shaft and films (system.py, paper eq. 13):
 * assembly, the corrector's tangents and chord, the LU that works on the system's structure
 * (banded apart from the crank-node and mechanism rows and columns) and keeps its operations to
 * solve again with a new right-hand side, and the residual at an iterate. */
/* where each row of the system can have nonzeros (set up once, from the shaft matrices): a shaft
 * row in its band, the rows and columns of the crank node and the mechanism */
static void find_structure(Kernel *kernel)
{
    int nd = kernel->ndof;
    const double *mass = kernel->mass, *stiff = kernel->stiffness, *damp = kernel->damping;
    const double *gyro = kernel->gyroscopic;
    for (int i = 0; i < nd; i++) {
        int lo = nd, hi = 0;
        for (int j = 0; j < nd; j++) {
            int k = i * nd + j;
            if (mass[k] != 0.0 || stiff[k] != 0.0 || damp[k] != 0.0 || gyro[k] != 0.0) {
                if (j < lo) lo = j;
                hi = j + 1;
            }
        }
        kernel->band_lo[i] = lo < hi ? lo : 0;
        kernel->band_hi[i] = hi;
        for (int j = 0; j < nd; j++) kernel->base[i * kernel->nz + j] = mass[i * nd + j];
    }
    /* where each row of the system can have nonzeros: a shaft row in its band (the film chord
     * acts within a node), a crank-node row also on the mechanism unknowns; a mechanism row on
     * the crank-node accelerations and the mechanism unknowns, the torque row also on the journals'
     * (the asperity friction's chord; see equations, add_chord) */
    int crank_lo = kernel->cfg.crank_dofs[0], torque_lo;
    for (int i = 1; i < 4; i++) if (kernel->cfg.crank_dofs[i] < crank_lo) crank_lo = kernel->cfg.crank_dofs[i];
    torque_lo = crank_lo;
    for (int b = 0; b < 2; b++)
        for (int r = 0; r < 2; r++) if (JOURNAL_DOF(kernel, b, r) < torque_lo) torque_lo = JOURNAL_DOF(kernel, b, r);
    int nz = kernel->nz;
    for (int i = 0; i < nz; i++) {
        int crank_row = 0;
        for (int k = 0; k < 4; k++) crank_row |= i == kernel->cfg.crank_dofs[k];
        kernel->row_start0[i] = i < nd ? kernel->band_lo[i] : crank_lo;
        kernel->row_start0[nz + i] = i == nd + TORQUE_ROW ? torque_lo : kernel->row_start0[i];
        kernel->row_end0[i] = i < nd && !crank_row ? kernel->band_hi[i] : nz;
        int first = kernel->row_start0[i] < kernel->row_start0[nz + i] ? kernel->row_start0[i] : kernel->row_start0[nz + i];
        kernel->copy_start[i] = first < i ? first : i;
    }
    for (int coupled = 0; coupled < 2; coupled++) {
        const int *start = kernel->row_start0 + coupled * nz;
        int *limit = kernel->row_limit + coupled * nz;
        for (int k = 0; k < nz; k++) {
            int last = k;
            for (int i = 0; i < nz; i++) if (start[i] <= k && i > last) last = i;
            limit[k] = k > 0 && limit[k - 1] > last ? limit[k - 1] : last;
        }
    }
}

/* the cylinder pressure (Pa) at the end of the step being tried (kernel->step_time) with the mechanism
 * at k and crank speed omega: the real gas solved over the step and kept as the step's last solve
 * (system.CompressorSystem._step_pressure); 0 where the gas fails */
static int step_pressure(Kernel *kernel, const Kinematics *k, double omega, double *p)
{
    if (kernel->cfg.real_gas) {
        CylinderGas start;
        cylinder_gas_from(kernel->inputs + IN_CYLINDER, &start);
        if (!cylinder_advance(kernel, &start, cylinder_volume(kernel, k->xb), omega, kernel->step_time,
                              &kernel->cylinder_end))
            return 0;
        if (kernel->inputs[IN_USE_PRESSURE_INPUT] == 0.0) { *p = kernel->cylinder_end.pressure; return 1; }
    }
    *p = cylinder_pressure(kernel, k->xb);
    return 1;
}

/* global matrix kernel->a and right-hand side kernel->rhs at X = x, V = v (paper eq. 13) at the end
 * of the step being tried (kernel->step_time) */
static int equations(Kernel *kernel, const double *x, const double *v)
{
    Crank s = crank_of(kernel, x, v);
    Kinematics k;
    if (!kinematics(kernel, &s, &k, &kernel->fail)) return 0;
    double pressure;
    if (!step_pressure(kernel, &k, s.dtheta, &pressure)) return 0;
    double force = gas_force(kernel, pressure);
    int nz = kernel->nz;
    if (kernel->factored) {   /* the last LU left row i nonzero in [i, row_end[i]) only: copy the base over
                               * that and the assembly's columns, not the whole matrix (20 % of the kernel's instructions) */
        for (int i = 0; i < nz; i++) {
            int lo = kernel->copy_start[i], hi = kernel->row_end[i] > kernel->row_end0[i] ? kernel->row_end[i] : kernel->row_end0[i];
            memcpy(kernel->a + i * nz + lo, kernel->base + i * nz + lo, sizeof(double) * (hi - lo));
        }
    } else if (!kernel->assembled) {   /* else the assembly below writes the same entries again */
        memcpy(kernel->a, kernel->base, sizeof(double) * nz * nz);
    }
    kernel->factored = 0;
    kernel->assembled = 1;   /* until add_chord or solve change other entries */
    kernel->coupled = 0;   /* until add_chord puts the asperity friction's chord in */
    const double *q = x + 1, *dq = v + 1;
    int nd = kernel->ndof;
    /* The shaft's elastic forces are sums of terms up to ~1e6 N that cancel to ~1 N for a rigid-body
     * motion, which has none: summed plainly, their rounding (~1e-10 N) makes the forces rough in
     * the positions, which finite-difference Jacobians (scipy's) cannot take. So K q and D q' are
     * summed over the motion off the rigid line through the journals, and that line's forces
     * (kernel->rigid's K and D columns, ~0) added: the terms are then those of the elastic
     * deflection alone. Three separate sums, as system.py: summed together, the damping terms would
     * be rounded at the level of the elastic ones. */
    const int *ju = kernel->cfg.journal_dofs, *jl = kernel->cfg.journal_dofs + 2;
    double cq[4] = {q[ju[0]], q[jl[0]], q[ju[1]], q[jl[1]]}, cv[4] = {dq[ju[0]], dq[jl[0]], dq[ju[1]], dq[jl[1]]};
    const double *line = kernel->rigid, *k_line = line + 4 * nd, *d_line = k_line + 4 * nd;
    double *qe = kernel->off_line, *ve = qe + nd;
    for (int j = 0; j < nd; j++) {
        const double *r = line + 4 * j;
        qe[j] = q[j] - (r[0] * cq[0] + r[1] * cq[1] + r[2] * cq[2] + r[3] * cq[3]);
        ve[j] = dq[j] - (r[0] * cv[0] + r[1] * cv[1] + r[2] * cv[2] + r[3] * cv[3]);
    }
    for (int i = 0; i < nd; i++) {
        int lo = kernel->band_lo[i], hi = kernel->band_hi[i];
        const double *kl = k_line + 4 * i, *dl = d_line + 4 * i;
        double gd = 0.0, kq = kl[0] * cq[0] + kl[1] * cq[1] + kl[2] * cq[2] + kl[3] * cq[3];
        double dv = dl[0] * cv[0] + dl[1] * cv[1] + dl[2] * cv[2] + dl[3] * cv[3];
        for (int j = lo; j < hi; j++) {
            gd += kernel->gyroscopic[i * nd + j] * dq[j];
            kq += kernel->stiffness[i * nd + j] * qe[j];
            dv += kernel->damping[i * nd + j] * ve[j];
        }
        kernel->rhs[i] = -dv - s.dtheta * gd - kq;
    }
    mechanism_rows(kernel, &s, &k, force, shaft_torque(kernel, s.dtheta));
    for (int b = 0; b < 2; b++) {
        int i = JOURNAL_DOF(kernel, b, 0), j = JOURNAL_DOF(kernel, b, 1);
        double fx, fy, friction;
        if (!bearing_loads(&kernel->bearings[b], q[i], q[j], dq[i], dq[j], v[0], &fx, &fy, &friction,
                           &kernel->fail)) {
            kernel->fail.bearing = b;
            return 0;
        }
        kernel->rhs[i] += fx + kernel->inputs[IN_PRELOAD_X];
        kernel->rhs[j] += fy + kernel->inputs[IN_PRELOAD_Y];
        kernel->rhs[nd + TORQUE_ROW] -= friction;   /* against the rotation; left out of the chord, as in Python */
    }
    double phase = s.theta + kernel->cfg.unbalance_phase;
    double w2 = kernel->cfg.unbalance * s.dtheta * s.dtheta;
    kernel->rhs[kernel->cfg.motor_dofs[0]] += w2 * cos(phase);
    kernel->rhs[kernel->cfg.motor_dofs[1]] += w2 * sin(phase);
    return 1;
}

/* whether a journal touches its asperities at X = x (system.CompressorSystem.on_asperities) */
static int system_on_asperities(const Kernel *kernel, const double *x)
{
    for (int b = 0; b < 2; b++)
        if (on_asperities(&kernel->bearings[b], x[1 + JOURNAL_DOF(kernel, b, 0)], x[1 + JOURNAL_DOF(kernel, b, 1)]))
            return 1;
    return 0;
}

/* tangent data at (x, v): omega, torque slope -d(T - T_friction)/domega, per bearing K and C (2x2)
 * and the asperity friction torque's slope in the journal position (x, y) */
static int tangents(Kernel *kernel, const double *x, const double *v, double *tan)
{
    tan[TAN_OMEGA] = v[0];
    tan[TAN_MOTOR_SLOPE] = 0.0;
    if (kernel->inputs[IN_USE_TORQUE_INPUT] == 0.0) {
        /* as system.CompressorSystem.tangents */
        double h = kernel->cfg.motor_slope_step * kernel->cfg.synchronous_speed;
        tan[TAN_MOTOR_SLOPE] = -(motor_torque(kernel, v[0] + h) - motor_torque(kernel, v[0] - h)) / (2.0 * h);
    }
    for (int b = 0; b < 2; b++) {
        int i = 1 + JOURNAL_DOF(kernel, b, 0), j = 1 + JOURNAL_DOF(kernel, b, 1);
        double slopes[3];
        if (!bearing_jacobian(&kernel->bearings[b], x[i], x[j], v[i], v[j], v[0], tan + TAN_K(b), tan + TAN_C(b),
                              &kernel->fail)
            || !friction_slopes(&kernel->bearings[b], x[i], x[j], v[0], slopes, &kernel->fail)) {
            kernel->fail.bearing = b;
            return 0;
        }
        tan[TAN_MOTOR_SLOPE] += slopes[0];   /* T - T_friction in the torque row */
        tan[TAN_FRICTION_XY(b)] = slopes[1];
        tan[TAN_FRICTION_XY(b) + 1] = slopes[2];
    }
    return 1;
}

/* add the chord bh2 Kt + gh Ct to the X-DOF block and chord a_k to the right-hand side */
static void add_chord(Kernel *kernel, const double *tan, double bh2, double gh, const double *a_k)
{
    kernel->assembled = 0;
    int nd = kernel->ndof, m0 = nd;
    const double *ak = a_k + 1;
    for (int i = 0; i < nd; i++) {
        double extra = 0.0;
        for (int j = kernel->band_lo[i]; j < kernel->band_hi[i]; j++) {
            double ch = bh2 * kernel->stiffness[i * nd + j]
                        + gh * (kernel->damping[i * nd + j] + tan[TAN_OMEGA] * kernel->gyroscopic[i * nd + j]);
            A(i, j) += ch;
            extra += ch * ak[j];
        }
        kernel->rhs[i] += extra;
    }
    for (int b = 0; b < 2; b++) {
        const double *kb = tan + TAN_K(b), *cb = tan + TAN_C(b);
        for (int r = 0; r < 2; r++)
            for (int col = 0; col < 2; col++) {
                int i = JOURNAL_DOF(kernel, b, r), j = JOURNAL_DOF(kernel, b, col);
                double ch = bh2 * kb[2 * r + col] + gh * cb[2 * r + col];
                A(i, j) += ch;
                kernel->rhs[i] += ch * ak[j];
            }
    }
    double ch = gh * tan[TAN_MOTOR_SLOPE];
    A(m0 + TORQUE_ROW, m0 + THETA_UNKNOWN) += ch;
    kernel->rhs[m0 + TORQUE_ROW] += ch * a_k[0];
    for (int b = 0; b < 2; b++)   /* the asperity friction torque's slope in the journal position */
        for (int r = 0; r < 2; r++) {
            int j = JOURNAL_DOF(kernel, b, r);
            double cj = bh2 * tan[TAN_FRICTION_XY(b) + r];
            if (cj == 0.0) continue;
            A(m0 + TORQUE_ROW, j) += cj;
            kernel->rhs[m0 + TORQUE_ROW] += cj * ak[j];
            kernel->coupled = 1;
        }
}

/* solve kernel->a z = kernel->rhs into kernel->z: LU with scaled partial pivoting (a row's candidate pivot
 * relative to the row's largest entry: the rows mix forces, moments and kinematic constraints;
 * measured backward error 1e-18 where plain partial pivoting gives 7e-15). It works on the
 * structure set up in cf_new (the coupled one where the matrix holds the asperity friction's chord):
 * row i has its nonzeros in [row_start0, row_end0) as assembled, and
 * no row below row_limit[k] has a nonzero in column k, before or after eliminations and swaps
 * (row_limit grows with k). So a column's pivot search and eliminations visit only the rows
 * down to row_limit[k], and each row operation stops at the pivot row's last nonzero. */
static int back_substitute(Kernel *kernel, const double *b, double *out);

static int solve(Kernel *kernel)
{
    int n = kernel->nz;
    double *a = kernel->a, *b = kernel->rhs;
    int *end = kernel->row_end;
    const int *start = kernel->row_start0 + (kernel->coupled ? n : 0);
    const int *limit = kernel->row_limit + (kernel->coupled ? n : 0);
    double *inv_row_max = kernel->work + 8 * kernel->n;   /* implicit row scaling for the pivot choice */
    int ops = 0;
    memcpy(end, kernel->row_end0, sizeof(int) * n);
    for (int i = 0; i < n; i++) {
        double big = 0.0;
        for (int j = start[i]; j < end[i]; j++) if (fabs(a[i * n + j]) > big) big = fabs(a[i * n + j]);
        if (!(big > 0.0)) { kernel->fail.kind = FAILURE_SINGULAR; return 0; }
        inv_row_max[i] = 1.0 / big;
    }
    for (int k = 0; k < n; k++) {
        int p = k, last = limit[k];
        double best = fabs(a[k * n + k]) * inv_row_max[k];
        for (int i = k + 1; i <= last; i++) {
            double v = fabs(a[i * n + k]) * inv_row_max[i];
            if (v > best) { best = v; p = i; }
        }
        if (!(best > 0.0)) { kernel->fail.kind = FAILURE_SINGULAR; return 0; }
        kernel->pivot[k] = p;
        kernel->op_start[k] = ops;
        if (p != k) {
            int e = end[p] > end[k] ? end[p] : end[k];
            for (int j = k; j < e; j++) { double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t; }
            double t = b[k]; b[k] = b[p]; b[p] = t;
            int te = end[k]; end[k] = end[p]; end[p] = te;
            t = inv_row_max[k]; inv_row_max[k] = inv_row_max[p]; inv_row_max[p] = t;
        }
        double inv = 1.0 / a[k * n + k];
        const double *rk = a + k * n;
        int ek = end[k];
        for (int i = k + 1; i <= last; i++) {
            double *ri = a + i * n;
            if (ri[k] == 0.0) continue;
            double f = ri[k] * inv;
            ri[k] = 0.0;
            kernel->op_row[ops] = i;
            kernel->op_factor[ops++] = f;
            for (int j = k + 1; j < ek; j++) ri[j] -= f * rk[j];
            b[i] -= f * b[k];
            if (ek > end[i]) end[i] = ek;
        }
    }
    kernel->op_start[n] = ops;
    kernel->factored = 1;
    kernel->assembled = 0;
    return back_substitute(kernel, b, kernel->z);
}

/* out = U^-1 b with the U the last LU left in kernel->a; 0 on a non-finite value */
static int back_substitute(Kernel *kernel, const double *b, double *out)
{
    int n = kernel->nz;
    const int *end = kernel->row_end;
    for (int k = n - 1; k >= 0; k--) {
        double s = b[k];
        const double *rk = kernel->a + k * n;
        for (int j = k + 1; j < end[k]; j++) s -= rk[j] * out[j];
        out[k] = s / rk[k];
        if (!isfinite(out[k])) { kernel->fail.kind = FAILURE_NONFINITE_SOLUTION; return 0; }
    }
    return 1;
}

/* out = M^-1 b with the matrix M of the last LU (solve): its row swaps and eliminations replayed on
 * b (overwritten), then its U */
static int resolve(Kernel *kernel, double *b, double *out)
{
    for (int k = 0; k < kernel->nz; k++) {
        int p = kernel->pivot[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
        for (int o = kernel->op_start[k]; o < kernel->op_start[k + 1]; o++) b[kernel->op_row[o]] -= kernel->op_factor[o] * b[k];
    }
    return back_substitute(kernel, b, out);
}

/* r = rhs - A z at X = x, V = v for the iterate z = kernel->z: the system assembled into res_a,
 * res_rhs, so that the LU in kernel->a stays */
static int residual(Kernel *kernel, const double *x, const double *v, double *r)
{
    double *a = kernel->a, *rhs = kernel->rhs;
    int factored = kernel->factored, assembled = kernel->assembled, coupled = kernel->coupled, nz = kernel->nz;
    kernel->a = kernel->res_a;
    kernel->rhs = kernel->res_rhs;
    kernel->factored = 0;
    kernel->assembled = 1;   /* res_a holds the base (cf_new) and the assembly's entries only */
    int ok = equations(kernel, x, v);
    kernel->a = a;
    kernel->rhs = rhs;
    kernel->factored = factored;
    kernel->assembled = assembled;
    kernel->coupled = coupled;
    if (!ok) return 0;
    for (int i = 0; i < nz; i++) {
        double s = kernel->res_rhs[i];
        const double *ri = kernel->res_a + i * nz;
        for (int j = kernel->row_start0[i]; j < kernel->row_end0[i]; j++) s -= ri[j] * kernel->z[j];
        r[i] = s;
    }
    return 1;
}

/* accelerations of the Newmark DOFs X = (theta, q) from the solution z */
static void accelerations(const Kernel *kernel, double *acc)
{
    acc[0] = kernel->z[kernel->ndof + THETA_UNKNOWN];
    for (int d = 0; d < kernel->ndof; d++) acc[1 + d] = kernel->z[d];
}

/* the solution z of the system in system.py's order (mechanism unknowns first) */
static void z_to_python(const Kernel *kernel, double *out)
{
    memcpy(out, kernel->z + kernel->ndof, sizeof(double) * MECHANISM_UNKNOWNS);
    memcpy(out + MECHANISM_UNKNOWNS, kernel->z, sizeof(double) * kernel->ndof);
}

/* out: the evaluation at (x, v) (contract.h's OUTPUT_*, declarations.Evaluation): the mechanism's
 * and the gas's values, then each bearing's film values; 0 on failure (kernel->fail says why) */
static int outputs(Kernel *kernel, const double *x, const double *v, double *out)
{
    Crank s = crank_of(kernel, x, v);
    Kinematics k;
    if (!kinematics(kernel, &s, &k, &kernel->fail)) return 0;
    double p = cylinder_pressure(kernel, k.xb);
    out[OUTPUT_PISTON_POSITION] = k.xb; out[OUTPUT_PISTON_VELOCITY] = k.dxb; out[OUTPUT_ROD_ANGLE] = k.alpha;
    out[OUTPUT_GAS_FORCE] = gas_force(kernel, p);
    out[OUTPUT_CYLINDER_PRESSURE] = p;
    out[OUTPUT_APPLIED_TORQUE] = shaft_torque(kernel, s.dtheta);
    const double *gas = kernel->inputs + IN_CYLINDER;   /* the real gas's, 0 with the polytropic cylinder */
    int real = kernel->cfg.real_gas;
    out[OUTPUT_SUCTION_MASS_FLOW] = real ? gas[CYL_SUCTION_FLOW] : 0.0;
    out[OUTPUT_DISCHARGE_MASS_FLOW] = real ? gas[CYL_DISCHARGE_FLOW] : 0.0;
    out[OUTPUT_LEAK_MASS_FLOW] = real ? gas[CYL_LEAK_FLOW] : 0.0;
    out[OUTPUT_CYLINDER_TEMPERATURE] = real ? gas[CYL_TEMPERATURE] : 0.0;
    out[OUTPUT_SUCTION_VALVE_LIFT] = real ? gas[CYL_SUCTION_LIFT] : 0.0;
    out[OUTPUT_DISCHARGE_VALVE_LIFT] = real ? gas[CYL_DISCHARGE_LIFT] : 0.0;
    for (int b = 0; b < 2; b++) {
        int i = 1 + JOURNAL_DOF(kernel, b, 0), j = 1 + JOURNAL_DOF(kernel, b, 1);
        FilmValues f;
        if (!film(&kernel->bearings[b], x[i], x[j], v[i], v[j], v[0], 1, &f, &kernel->fail)) {
            kernel->fail.bearing = b;
            return 0;
        }
        film_values_to(&f, out + OUTPUT_UPPER_FILM + (OUTPUT_LOWER_FILM - OUTPUT_UPPER_FILM) * b);
    }
    return 1;
}
