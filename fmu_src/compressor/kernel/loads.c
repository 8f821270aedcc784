/* loads.kernel: the motor's torque-speed curve and the gas in the cylinder (loads.py), or the inputs
 * that replace them. */
static double motor_torque(const Kernel *kernel, double speed)
{
    double slip = 1.0 - speed / kernel->config[CFG_SYNCHRONOUS_SPEED];
    if (speed < kernel->config[CFG_START_CUTOUT_SPEED]) {   /* on the start winding */
        double sbs = kernel->config[CFG_START_BREAKDOWN_SLIP];
        return kernel->config[CFG_LOCKED_ROTOR_TORQUE] * (1.0 / sbs + sbs) / (slip / sbs + sbs / slip);
    }
    if (slip == 0.0) return 0.0;
    double sb = kernel->config[CFG_BREAKDOWN_SLIP];
    return 2.0 * kernel->config[CFG_BREAKDOWN_TORQUE] / (slip / sb + sb / slip);
}

static double shaft_torque(const Kernel *kernel, double speed)
{
    return kernel->inputs[IN_USE_TORQUE_INPUT] != 0.0 ? kernel->inputs[IN_CRANK_TORQUE]
                                                      : motor_torque(kernel, speed);
}

/* the stroke's polytrope at volume (m^3), without the valves (Pa) (loads.GasCycle.polytrope) */
static double polytrope(const Kernel *kernel, double volume, int compressing)
{
    const double *config = kernel->config;
    double n = config[CFG_POLYTROPIC_EXPONENT];
    return compressing ? config[CFG_SUCTION_PRESSURE] * pow(config[CFG_MAX_VOLUME] / volume, n)
                       : config[CFG_DISCHARGE_PRESSURE] * pow(config[CFG_CLEARANCE_VOLUME] / volume, n);
}

/* the stroke at volume (m^3) and piston velocity dxb (m/s), from the stroke `compressing` of the
 * last step (loads.GasCycle.stroke): the piston's direction while a valve is open, else unchanged;
 * that stroke's polytrope (Pa) into *p */
static int cylinder_stroke(const Kernel *kernel, double volume, double dxb, int compressing, double *p)
{
    *p = polytrope(kernel, volume, compressing);
    if (*p <= kernel->config[CFG_SUCTION_PRESSURE] || *p >= kernel->config[CFG_DISCHARGE_PRESSURE]) {
        int turned = dxb > 0.0;
        if (turned != compressing) *p = polytrope(kernel, volume, turned);
        return turned;
    }
    return compressing;
}

static double cylinder_volume(const Kernel *kernel, double xb)
{
    const double *config = kernel->config;
    return config[CFG_CLEARANCE_VOLUME] + config[CFG_PISTON_AREA] * (config[CFG_CRANK_RADIUS] + config[CFG_ROD_LENGTH] - xb);
}

/* cylinder pressure (Pa) at piston position xb (m) and velocity dxb (m/s) on the stroke after the
 * kernel's current one, inputs[IN_STROKE] (system.CompressorSystem.cylinder_pressure) */
static double cylinder_pressure(const Kernel *kernel, double xb, double dxb)
{
    if (kernel->inputs[IN_USE_PRESSURE_INPUT] != 0.0) return kernel->inputs[IN_GAS_PRESSURE];
    double p;
    cylinder_stroke(kernel, cylinder_volume(kernel, xb), dxb, kernel->inputs[IN_STROKE] != 0.0, &p);
    if (p < kernel->config[CFG_SUCTION_PRESSURE]) p = kernel->config[CFG_SUCTION_PRESSURE];
    if (p > kernel->config[CFG_DISCHARGE_PRESSURE]) p = kernel->config[CFG_DISCHARGE_PRESSURE];
    return p;
}
