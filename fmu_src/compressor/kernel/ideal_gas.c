/* ideal_gas.c: the ideal gas of constant specific heats (ideal_gas.IdealGas.state): T = u / c_v,
 * p = rho R T, h = kappa u, c = sqrt(kappa R T), constant viscosity and conductivity; 0 for a density
 * or energy that is not positive. */
static int ideal_state(const Config *cfg, double rho, double u, GasState *out)
{
    if (!(rho > 0.0 && u > 0.0 && isfinite(rho) && isfinite(u))) return 0;
    double r = cfg->ideal_gas_constant, kappa = cfg->ideal_kappa;
    double t = u / cfg->ideal_cv;
    out->p = rho * r * t;
    out->T = t;
    out->h = kappa * u;
    out->c = sqrt(kappa * r * t);
    out->mu = cfg->ideal_viscosity;
    out->conductivity = cfg->ideal_conductivity;
    return 1;
}
