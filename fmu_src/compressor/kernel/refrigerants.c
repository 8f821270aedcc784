/* refrigerants.c: a refrigerant's superheated-vapour table (refrigerants.RefrigerantTable.state): in
 * xi = ln rho the edges u_g (dew line) and u_top (T_MAX) by 1-D Catmull-Rom, x = (u - u_g) / (u_top - u_g),
 * then ln p, T, c, ln mu, ln lambda by bicubic Catmull-Rom in (xi, x); h = u + p / rho. A state
 * outside the table (density or x beyond its ends) is a failure, never an extrapolation. */
static void gas_table_from(const double *values, GasTable *g)
{
    g->n_rho = (int)values[GAS_TABLE_N_RHO]; g->n_x = (int)values[GAS_TABLE_N_X]; g->pad = (int)values[GAS_TABLE_PAD];
    g->xi_min = values[GAS_TABLE_XI_MIN]; g->dxi = values[GAS_TABLE_DXI];
    g->x_tol = values[GAS_TABLE_X_TOL]; g->xi_tol = values[GAS_TABLE_XI_TOL];
    g->values = values + GAS_TABLE_SIZE;
    g->u_g = g->values + (size_t)(g->n_rho + g->pad) * (g->n_x + g->pad) * GAS_QUANTITIES;
    g->u_top = g->u_g + g->n_rho + g->pad;
}

/* the gas at density rho (kg/m^3) and internal energy u (J/kg); 0 outside the table */
static int table_state(const GasTable *g, double rho, double u, GasState *out)
{
    if (!(rho > 0.0) || !isfinite(rho)) return 0;
    double xi = log(rho);
    double s = (xi - g->xi_min) / g->dxi;
    if (s < -g->xi_tol / g->dxi || s > g->n_rho - 1 + g->xi_tol / g->dxi) return 0;
    int k = (int)s;
    if (k < 0) k = 0;
    if (k > g->n_rho - 2) k = g->n_rho - 2;
    double w[4], dw[4];
    cubic_weights(s - k, w, dw);
    const double *ug = g->u_g, *ut = g->u_top;
    double u_g = w[0] * ug[k] + w[1] * ug[k + 1] + w[2] * ug[k + 2] + w[3] * ug[k + 3];
    double u_top = w[0] * ut[k] + w[1] * ut[k + 1] + w[2] * ut[k + 2] + w[3] * ut[k + 3];
    double x = (u - u_g) / (u_top - u_g);
    if (!(x >= -g->x_tol) || !(x <= 1.0 + g->x_tol)) return 0;
    double sx = x * (g->n_x - 1);
    int j = (int)sx;
    if (j < 0) j = 0;
    if (j > g->n_x - 2) j = g->n_x - 2;
    double v[4], dv[4];
    cubic_weights(sx - j, v, dv);
    double value[GAS_QUANTITIES] = {0.0};
    int row = (g->n_x + g->pad) * GAS_QUANTITIES;
    for (int a = 0; a < 4; a++) {
        const double *n0 = g->values + (size_t)(k + a) * row + (size_t)j * GAS_QUANTITIES;
        const double *n1 = n0 + GAS_QUANTITIES, *n2 = n1 + GAS_QUANTITIES, *n3 = n2 + GAS_QUANTITIES;
        for (int q = 0; q < GAS_QUANTITIES; q++) {
            if (q == GAS_QUANTITY_S) continue;   /* the entropy: Python's only */
            double along = v[0] * n0[q] + v[1] * n1[q] + v[2] * n2[q] + v[3] * n3[q];
            value[q] += w[a] * along;
        }
    }
    out->p = exp(value[GAS_QUANTITY_LN_P]);
    out->T = value[GAS_QUANTITY_T];
    out->h = u + out->p / rho;
    out->c = value[GAS_QUANTITY_C];
    out->mu = exp(value[GAS_QUANTITY_LN_MU]);
    out->conductivity = exp(value[GAS_QUANTITY_LN_CONDUCTIVITY]);
    return 1;
}
