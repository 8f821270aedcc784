/* loads.kernel: the motor's torque-speed curve and the gas in the cylinder (loads.py), or the inputs
 * that replace them. */
static double motor_torque(const Kernel *kernel, double speed)
{
    double slip = 1.0 - speed / kernel->cfg.synchronous_speed;
    if (speed < kernel->cfg.start_cutout_speed) {   /* on the start winding */
        double sbs = kernel->cfg.start_breakdown_slip;
        return kernel->cfg.locked_rotor_torque * (1.0 / sbs + sbs) / (slip / sbs + sbs / slip);
    }
    if (slip == 0.0) return 0.0;
    double sb = kernel->cfg.breakdown_slip;
    return 2.0 * kernel->cfg.breakdown_torque / (slip / sb + sb / slip);
}

static double shaft_torque(const Kernel *kernel, double speed)
{
    return kernel->inputs[IN_USE_TORQUE_INPUT] != 0.0 ? kernel->inputs[IN_CRANK_TORQUE]
                                                      : motor_torque(kernel, speed);
}

static double cylinder_volume(const Kernel *kernel, double xb)
{
    const Config *cfg = &kernel->cfg;
    return cfg->clearance_volume + cfg->piston_area * (cfg->crank_radius + cfg->rod_length - xb);
}

/* a polytrope's pressure (Pa) with the valves: held at the inputs' p_s or p_d while one is open
 * (loads.GasCycle.valves) */
static double valves(const Kernel *kernel, double p)
{
    if (p < kernel->inputs[IN_SUCTION_PRESSURE]) p = kernel->inputs[IN_SUCTION_PRESSURE];
    if (p > kernel->inputs[IN_DISCHARGE_PRESSURE]) p = kernel->inputs[IN_DISCHARGE_PRESSURE];
    return p;
}

/* cylinder pressure (Pa) at piston position xb (m) with the last accepted step's gas: the input, the
 * gas on its polytrope from there, inputs[IN_CYLINDER_GAS] = (pressure, volume), or the real gas's
 * (inputs[IN_CYLINDER]) (system.CompressorSystem.cylinder_pressure) */
static double cylinder_pressure(const Kernel *kernel, double xb)
{
    if (kernel->inputs[IN_USE_PRESSURE_INPUT] != 0.0) return kernel->inputs[IN_GAS_PRESSURE];
    if (kernel->cfg.real_gas) return kernel->inputs[IN_CYLINDER + CYL_PRESSURE];
    const double *gas = kernel->inputs + IN_CYLINDER_GAS;
    return valves(kernel, gas[0] * pow(gas[1] / cylinder_volume(kernel, xb), kernel->cfg.polytropic_exponent));
}

/* the pressure behind the piston (Pa): gas.shell_pressure, or with the real gas the suction line's
 * (system.CompressorSystem.shell_pressure) */
static double shell_pressure(const Kernel *kernel)
{
    return kernel->cfg.real_gas ? kernel->inputs[IN_SUCTION_PRESSURE] : kernel->cfg.shell_pressure;
}

/* the net gas force on the piston along X (N) at cylinder pressure p (Pa) (system.CompressorSystem.gas_force) */
static double gas_force(const Kernel *kernel, double p)
{
    return -(p - shell_pressure(kernel)) * kernel->cfg.piston_area;
}

/* the in-step law's gas (inputs[IN_CYLINDER_GAS]: pressure, volume; inputs[IN_CYLINDER]: the real gas)
 * from the state buffer s */
static void gas_inputs_from(Kernel *kernel, const double *s)
{
    kernel->inputs[IN_CYLINDER_GAS] = s[ST_CYLINDER_GAS];
    kernel->inputs[IN_CYLINDER_GAS + 1] = s[ST_CYLINDER_GAS + 1];
    memcpy(kernel->inputs + IN_CYLINDER, s + ST_CYLINDER, sizeof(double) * CYL_SIZE);
}

/* the gas state gas = (pressure, volume, volume rate) after a step of h (s) to volume (m^3) and
 * rate (m^3/s) (loads.GasCycle.after_step): a valve open at the step's start closes where the piston
 * turns within it; with both valves closed at the end the gas leaks for h at the end's pressure */
static void gas_after_step(const Kernel *kernel, double *gas, double volume, double rate, double h)
{
    const Config *cfg = &kernel->cfg;
    double ps = kernel->inputs[IN_SUCTION_PRESSURE], pd = kernel->inputs[IN_DISCHARGE_PRESSURE];
    double n = cfg->polytropic_exponent;
    double start = gas[1];
    if ((gas[0] == ps || gas[0] == pd) && gas[2] * rate < 0.0) {   /* loads.GasCycle.turning_volume */
        double turn = gas[1] + 0.5 * gas[2] * h * gas[2] / (gas[2] - rate);
        if (gas[2] > 0.0) start = fmax(fmax(turn, gas[1]), volume);
        else start = fmin(fmin(turn, gas[1]), volume);
    }
    double p = gas[0] * pow(start / volume, n);
    if (ps < p && p < pd) {   /* loads.GasCycle.leak_rate */
        double shell = cfg->shell_pressure;
        p *= exp(-h * (n * cfg->leak_conductance * (p * p - shell * shell) / (p * volume)));
    }
    gas[0] = valves(kernel, p);
    gas[1] = volume;
    gas[2] = rate;
}
