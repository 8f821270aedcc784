/* api.c: the functions native.py calls (their ctypes signatures: native._SIGNATURES). Each sets
 * the inputs, clears the failure and calls one function of the other parts; a failure is written
 * into the caller's record (contract.h's FAIL_*) and its kind returned. */
/* the contract as compiled (contract.h): every field's group, name, offset and size, for native.py
 * to compare with kernel_contract.py's; *count: the number of fields */
const ContractField *cf_contract(int *count)
{
    *count = (int)(sizeof(CONTRACT) / sizeof(CONTRACT[0]));
    return CONTRACT;
}

void cf_free(Kernel *kernel)
{
    if (!kernel) return;
    free(kernel->mass); free(kernel->stiffness); free(kernel->damping); free(kernel->gyroscopic);
    free(kernel->band_lo); free(kernel->band_hi); free(kernel->scale); free(kernel->base);
    free(kernel->a); free(kernel->rhs); free(kernel->z); free(kernel->work); free(kernel->row_end);
    free(kernel->row_start0); free(kernel->row_end0); free(kernel->row_limit); free(kernel->copy_start);
    free(kernel->next); free(kernel->res_a); free(kernel->res_rhs); free(kernel->pivot); free(kernel->op_start);
    free(kernel->op_row); free(kernel->op_factor); free(kernel->rigid); free(kernel->off_line);
    free(kernel);
}

Kernel *cf_new(const double *config, int count, const double *mass, const double *stiff, const double *damp,
               const double *gyro, const double *rigid, const double *scale, const double *contact_table)
{
    if (count != CFG_SIZE) return NULL;
    Kernel *kernel = calloc(1, sizeof(Kernel));
    if (!kernel) return NULL;
    config_from(config, &kernel->cfg);
    int nd = kernel->ndof = kernel->cfg.ndof;
    kernel->n = nd + 1;
    kernel->nz = nd + MECHANISM_UNKNOWNS;
    contact_table_from(contact_table, &kernel->contact_table);
    if (!bearing_from(config + CFG_UPPER_BEARING, &kernel->contact_table, &kernel->bearings[0])
        || !bearing_from(config + CFG_LOWER_BEARING, &kernel->contact_table, &kernel->bearings[1])) {
        free(kernel);
        return NULL;
    }
    for (int b = 0; b < 2; b++) {
        kernel->contact_cache[b].valid = 0;
        kernel->bearings[b].cache = &kernel->contact_cache[b];
    }
    valve_from(config + CFG_SUCTION_VALVE, &kernel->valves[0]);
    valve_from(config + CFG_DISCHARGE_VALVE, &kernel->valves[1]);
    kernel->cylinder_end.time = NAN;   /* no solve yet */
    size_t mat = sizeof(double) * nd * nd;
    kernel->mass = malloc(mat); kernel->stiffness = malloc(mat);
    kernel->rigid = malloc(sizeof(double) * 12 * nd); kernel->off_line = malloc(sizeof(double) * 2 * nd);
    kernel->damping = malloc(mat); kernel->gyroscopic = malloc(mat);
    kernel->band_lo = malloc(sizeof(int) * nd); kernel->band_hi = malloc(sizeof(int) * nd);
    kernel->scale = malloc(sizeof(double) * kernel->n);
    kernel->base = calloc((size_t)kernel->nz * kernel->nz, sizeof(double));
    kernel->a = malloc(sizeof(double) * kernel->nz * kernel->nz);
    kernel->rhs = malloc(sizeof(double) * kernel->nz);
    kernel->z = malloc(sizeof(double) * kernel->nz);
    kernel->work = malloc(sizeof(double) * (8 * kernel->n + 3 * kernel->nz));
    kernel->res_a = malloc(sizeof(double) * kernel->nz * kernel->nz);
    kernel->res_rhs = malloc(sizeof(double) * kernel->nz);
    kernel->pivot = malloc(sizeof(int) * kernel->nz);
    kernel->op_start = malloc(sizeof(int) * (kernel->nz + 1));
    kernel->op_row = malloc(sizeof(int) * kernel->nz * kernel->nz);
    kernel->op_factor = malloc(sizeof(double) * kernel->nz * kernel->nz);
    kernel->row_end = malloc(sizeof(int) * kernel->nz);
    kernel->row_start0 = malloc(sizeof(int) * 2 * kernel->nz);
    kernel->row_end0 = malloc(sizeof(int) * kernel->nz);
    kernel->row_limit = malloc(sizeof(int) * 2 * kernel->nz);
    kernel->copy_start = malloc(sizeof(int) * kernel->nz);
    kernel->next = malloc(sizeof(double) * state_size(kernel));
    if (!(kernel->mass && kernel->stiffness && kernel->damping && kernel->gyroscopic && kernel->band_lo
          && kernel->band_hi && kernel->scale && kernel->base && kernel->a && kernel->rhs && kernel->z
          && kernel->work && kernel->row_end && kernel->row_start0 && kernel->row_end0 && kernel->row_limit
          && kernel->copy_start && kernel->next && kernel->res_a && kernel->res_rhs && kernel->pivot
          && kernel->op_start && kernel->op_row && kernel->op_factor && kernel->rigid && kernel->off_line)) {
        cf_free(kernel);
        return NULL;
    }
    memcpy(kernel->mass, mass, mat); memcpy(kernel->stiffness, stiff, mat);
    memcpy(kernel->damping, damp, mat); memcpy(kernel->gyroscopic, gyro, mat);
    memcpy(kernel->rigid, rigid, sizeof(double) * 12 * nd);
    memcpy(kernel->scale, scale, sizeof(double) * kernel->n);
    find_structure(kernel);
    memcpy(kernel->res_a, kernel->base, sizeof(double) * kernel->nz * kernel->nz);
    return kernel;
}

/* hand the kernel the impedance table of finite bearing `which` (0 upper, 1 lower); Python keeps
 * the array alive as long as the kernel */
void cf_set_table(Kernel *kernel, int which, const double *values, const double *dims)
{
    table_from(values, dims, &kernel->bearings[which].table);
}

/* hand the kernel its refrigerant's table (kernel_contract.GAS_TABLE and its arrays); Python keeps the
 * array alive as long as the kernel */
void cf_set_gas_table(Kernel *kernel, const double *table)
{
    gas_table_from(table, &kernel->gas_table);
}

int cf_state_size(Kernel *kernel) { return state_size(kernel); }

/* the inputs of a call from Python, at the time of the real gas's state (a step of length 0) */
static void set_inputs(Kernel *kernel, const double *inputs)
{
    memcpy(kernel->inputs, inputs, sizeof(kernel->inputs));
    kernel->step_time = inputs[IN_CYLINDER + CYL_TIME];
}

/* one bearing's values (contract.h's BEARING_VALUE_*: its film values, K, C, the friction slopes) at a journal state;
 * config: its configuration block (BEARING_*); table, dims: the finite theory's table (else NULL);
 * contact: the Greenwood-Tripp table (CONTACT_TABLE); returns 0, the failure kind, or -1 for an
 * unknown theory or region code */
static int bearing_values(const double *config, const double *table, const double *dims, const ContactTable *contact,
                          double x, double y, double vx, double vy, double omega, double *out, double *fail)
{
    Bearing b;
    Failure f = {0};
    FilmValues values;
    if (!bearing_from(config, contact, &b)) return -1;
    if (b.theory == THEORY_FINITE) table_from(table, dims, &b.table);
    if (!film(&b, x, y, vx, vy, omega, 1, &values, &f)
        || !bearing_jacobian(&b, x, y, vx, vy, omega, out + BEARING_VALUE_K, out + BEARING_VALUE_C, &f)
        || !friction_slopes(&b, x, y, omega, out + BEARING_VALUE_FRICTION_SLOPES, &f)) {
        fail_out(&f, fail);
        return f.kind;
    }
    film_values_to(&values, out + BEARING_VALUE_FILM);
    return 0;
}

/* bearing_values at n states (x, y, vx, vy, omega each) into out (BEARING_VALUE_SIZE values each): many film
 * evaluations without a ctypes call each (tests, and the benchmark of one evaluation); returns 0 or
 * the first failure kind */
int cf_bearing_many(const double *config, const double *table, const double *dims, const double *contact_table,
                    const double *states, int n, double *out, double *fail)
{
    ContactTable contact;
    contact_table_from(contact_table, &contact);
    for (int i = 0; i < n; i++) {
        const double *s = states + 5 * i;
        int kind = bearing_values(config, table, dims, &contact, s[0], s[1], s[2], s[3], s[4],
                                  out + BEARING_VALUE_SIZE * i, fail);
        if (kind) return kind;
    }
    return 0;
}

/* matrix and right-hand side in the kernel's order (shaft first); returns 0 or the failure kind */
int cf_equations(Kernel *kernel, const double *inputs, const double *x, const double *v, double *a, double *rhs,
                 double *fail)
{
    set_inputs(kernel, inputs);
    memset(&kernel->fail, 0, sizeof(kernel->fail));
    if (!equations(kernel, x, v)) { fail_out(&kernel->fail, fail); return kernel->fail.kind; }
    memcpy(a, kernel->a, sizeof(double) * kernel->nz * kernel->nz);
    memcpy(rhs, kernel->rhs, sizeof(double) * kernel->nz);
    return 0;
}

int cf_solve(Kernel *kernel, const double *inputs, const double *x, const double *v, double *z, double *fail)
{
    set_inputs(kernel, inputs);
    memset(&kernel->fail, 0, sizeof(kernel->fail));
    if (!equations(kernel, x, v) || !solve(kernel)) { fail_out(&kernel->fail, fail); return kernel->fail.kind; }
    z_to_python(kernel, z);
    return 0;
}

/* Integrate the state buffer s in place to t_end: see advance (integrator.kernel); returns
 * ADVANCE_DONE, ADVANCE_ROWS_FULL or ADVANCE_FAILED */
int cf_advance(Kernel *kernel, const double *inputs, double *s, double t_end, double *rows, int max_rows,
               int *n_rows, double *fail)
{
    set_inputs(kernel, inputs);
    gas_inputs_from(kernel, s);   /* the state's, updated at each accepted step */
    kernel->guess_valid = 0;      /* the advance from its state alone (model.advance_to: forget_guess) */
    return advance(kernel, s, t_end, rows, max_rows, n_rows, fail);
}

/* the outputs (contract.h's OUTPUT_*) at (x, v); returns 0 or the failure kind */
int cf_outputs(Kernel *kernel, const double *inputs, const double *x, const double *v, double *out, double *fail)
{
    set_inputs(kernel, inputs);
    memset(&kernel->fail, 0, sizeof(kernel->fail));
    if (!outputs(kernel, x, v, out)) { fail_out(&kernel->fail, fail); return kernel->fail.kind; }
    return 0;
}
