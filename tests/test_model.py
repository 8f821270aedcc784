"""The default compressor model: periodic steady state, physical bounds, energy balance."""
import math

import numpy as np
import pytest

from compressor.loads import GasCycle, InductionMotor
from compressor.model import OUTPUT_NAMES, CompressorModel
from compressor.parameters import load_parameters
from compressor.simulation import simulate

PARAMS = load_parameters("table1")


@pytest.fixture(scope="module")
def run():
    return simulate(PARAMS, t_end=0.15, output_interval=5e-5)


def test_reaches_a_periodic_steady_state(run):
    revs = run.revolutions
    assert len(revs) >= 6
    a, b = revs[-2], revs[-1]
    for key in ("upper_h_min", "lower_h_min", "upper_p_max", "upper_max_orbit_radius", "mean_speed"):
        assert b[key] == pytest.approx(a[key], rel=5e-3), key


def test_orbits_stay_inside_the_clearance_and_speed_settles_near_the_papers(run):
    for b in ("upper", "lower"):
        radius = np.hypot(run[f"{b}_x"], run[f"{b}_y"])
        assert radius.max() < getattr(PARAMS.bearings, f"{b}_clearance")
        assert np.all(run[f"{b}_h_min"] > 0.0)
    rpm = run.revolutions[-1]["mean_speed"] * 60 / (2 * math.pi)
    assert rpm == pytest.approx(2990.0, rel=0.02)   # paper: 2990 rpm; our motor curve: 2-pole, 50 Hz
    # and where the motor curve meets the mean torque the gas cycle takes (Kloss curve, indicated
    # work / 2 pi): the speed ripple makes the mean of T(omega) differ from T(mean omega) by ~1e-4
    motor, mean_torque = InductionMotor.from_parameters(PARAMS), GasCycle.from_parameters(PARAMS).mean_torque()
    lo, hi = 0.5 * motor.synchronous_speed, motor.synchronous_speed
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if motor.torque(mid) > mean_torque else (lo, mid)
    assert run.revolutions[-1]["mean_speed"] == pytest.approx(lo, rel=1e-3)


def test_motor_energy_per_revolution_equals_the_indicated_work_plus_the_film_friction(run):
    """Periodic state: the kinetic energy returns, so input work = gas work + the films' viscous
    losses (0.5 %; what is left: squeeze films, shaft damping, the trapezoidal rule: 0.25 %
    measured). The indicated work lies within 2 % below the ideal cycle's on the nominal kinematics
    (measured 1.3 %: the crank centre's motion enlarges the dead volume at top dead centre, whose
    re-expansion returns more work, and the leak)."""
    rev = run.revolutions[-1]
    m = (run.time >= rev["t_start"]) & (run.time <= rev["t_end"])

    def work(power):
        return np.trapezoid(power[m], run.time[m])

    energy = work(run["applied_torque"] * run["crank_speed"])
    friction = work((run["upper_friction_torque"] + run["lower_friction_torque"]) * run["crank_speed"])
    indicated = -work(run["gas_force"] * run["piston_velocity"])
    assert 0.02 < friction / energy < 0.06    # Petroff's estimate: ~2 x 2.7e-3 N m of ~0.23 N m
    assert energy == pytest.approx(indicated + friction, rel=5e-3)
    assert 0.98 < indicated / GasCycle.from_parameters(PARAMS).indicated_work() < 1.0


def test_the_papers_observations_hold(run):
    rev = run.revolutions[-1]
    m = (run.time >= rev["t_start"]) & (run.time <= rev["t_end"])
    angle = (np.degrees(run["crank_angle"][m]) + 180.0) % 360.0 - 180.0   # degrees after TDC
    # the paper's qualitative claims (section 4, the README's claims table), as the paper states
    # them; this model gives 12x, h_min 30 deg after TDC and 30 deg after the pressure peak, and
    # models/crosscheck holds those numbers to 0.2..1 %
    # maximum film pressure more than 6x the cylinder pressure
    assert run["upper_p_max"][m].max() > 6.0 * run["cylinder_pressure"][m].max()
    # minimum film thickness just after top dead centre, after the pressure peak (a delay)
    at_h_min = angle[np.argmin(run["upper_h_min"][m])]
    at_p_max = angle[np.argmax(run["upper_p_max"][m])]
    assert 0.0 < at_h_min < 60.0
    assert at_h_min - at_p_max > 5.0          # the minimum film comes after the pressure peak
    # the X film force of the upper bearing follows the cylinder pressure
    corr = np.corrcoef(run["upper_force_x"][m], run["cylinder_pressure"][m])[0, 1]
    assert corr > 0.9


def test_every_output_is_finite_over_the_run(run):
    assert set(run.series) == set(OUTPUT_NAMES)
    for name in OUTPUT_NAMES:
        assert np.all(np.isfinite(run[name])), name


def test_csv_stream_holds_every_sample_including_the_last(tmp_path):
    path = tmp_path / "run.csv"
    result = simulate(PARAMS, t_end=0.0025, output_interval=1e-3, csv_path=path)
    rows = path.read_text().splitlines()
    assert rows[0].split(",")[:2] == ["time", OUTPUT_NAMES[0]]
    times = [float(r.split(",")[0]) for r in rows[1:]]
    assert times == list(result.time) and times[-1] == pytest.approx(0.0025)


NO_LEAK = PARAMS.with_values({"gas.piston_clearance": 0.0})


def nominal_path(gas, thetas):
    """Volumes (m^3) and volume rates per unit crank speed (m^3/rad) along the nominal kinematics."""
    rc, l = gas.rc, gas.l  # noqa: E741
    s, c = np.sin(thetas), np.cos(thetas)
    root = np.sqrt(l ** 2 - (rc * s) ** 2)
    x = rc * c + root
    dx = -rc * s - rc ** 2 * s * c / root
    return [gas.volume_at(xi) for xi in x], -gas.piston_area * dx


@pytest.mark.parametrize("degrees", [1.0, 0.5])
def test_the_gas_stepped_along_the_nominal_kinematics_is_the_ideal_cycle(degrees):
    """Without leak, the gas state stepped along the nominal slider-crank at 1 and 0.5 deg per step
    (two revolutions from bottom dead centre, 1 rad/s) gives the ideal cycle p(theta) of
    GasCycle.pressure at every step: its polytropes start where the piston turns, which the step
    finds from the linear rate within 3e-6 of p (measured 8.2e-7 / 2.0e-7: second order in the
    step), where the step's start volume would miss the top dead centre by ~(omega h)^2."""
    gas = GasCycle.from_parameters(NO_LEAK)
    h = math.radians(degrees)
    thetas = math.pi + 0.3 * h + h * np.arange(int(4 * math.pi / h))
    volumes, rates = nominal_path(gas, thetas)
    state = gas.start(volumes[0], rates[0])
    errors = []
    for theta, volume, rate in zip(thetas[1:], volumes[1:], rates[1:]):
        p = gas.pressure_on(state, volume)               # the step's pressure at its end ...
        state = gas.after_step(state, volume, rate, h)   # ... and the state it leaves
        errors.append(abs(state[0] - gas.pressure(theta)) / gas.pd)
        assert p == pytest.approx(state[0], abs=3e-3 * gas.pd)   # a turn within the step: the start volume's
    assert max(errors) < 3e-6 * degrees ** 2


def test_a_piston_rocking_in_mid_stroke_sees_a_conservative_gas_spring_without_leak():
    """A crank that turns back in mid-compression (stall, coast-down) with the valves closed and no
    leak: the gas does no net work over the back-and-forth (the pressure returns along its
    polytrope), where the piston's direction alone would jump to the re-expansion curve (here at
    p_s) and keep a quarter of the forward work (table1's gas, 1.1 / 15 bar: 0.088 J of 0.37 J)."""
    gas = GasCycle.from_parameters(NO_LEAK)
    forward = np.linspace(gas.v_max, 0.6 * gas.v_max, 400)          # compression, then back
    path = np.concatenate((forward, forward[::-1]))
    rate = np.concatenate((-np.ones(400), np.ones(400)))            # < 0 compresses
    state, pressures = gas.start(path[0], rate[0]), []
    for volume, r in zip(path, rate):
        pressures.append(gas.pressure_on(state, volume))
        state = gas.after_step(state, volume, r, 1e-4)
    work = -np.trapezoid(pressures, path)                           # work done on the gas (J)
    forward_work = -np.trapezoid(pressures[:400], forward)
    assert forward_work > 0.1
    assert abs(work) < 1e-9 * forward_work
    by_direction = [gas.valves(gas.polytrope(volume, r < 0.0)) for volume, r in zip(path, rate)]
    assert -np.trapezoid(by_direction, path) > 0.2 * forward_work   # 0.088 J of 0.37


def test_gas_trapped_at_rest_leaks_as_laminar_flow_through_the_piston_gap():
    """A piston at rest in mid-compression (valves closed, 8 bar, table1's 5 um gap): the pressure
    decays as the isothermal laminar gap flow says, mass flow = rho_mean (pi D c^3 / (12 mu L))
    (p - p_shell) with rho_mean = (p + p_shell) / (2 R T), while p V^n / m^n stays (the trapped
    gas's polytrope): dp/dt = -n (pi D c^3 / (24 mu L)) (p^2 - p_shell^2) / V, solved in closed
    form. 1 ms steps over 3 s (8 to 2.4 bar) within 1e-3 of the decay (first order in the step);
    at the shell pressure the suction valve holds it."""
    gas = GasCycle.from_parameters(PARAMS)
    g = PARAMS.gas
    diameter = PARAMS.mechanism.piston_diameter
    conductance = math.pi * diameter * g.piston_clearance ** 3 / (12.0 * g.gas_viscosity * g.piston_seal_length) / 2.0
    volume, p0, shell = 0.3 * gas.v_max, 8e5, gas.p_shell
    a = gas.n * conductance / volume
    state, h = [p0, volume, 0.0], 1e-3
    for k in range(1, 3001):
        state = gas.after_step(state, volume, 0.0, h)
        t = k * h
        # d p / dt = -a (p^2 - s^2): (p - s) / (p + s) = (p0 - s) / (p0 + s) exp(-2 s a t)
        r = (p0 - shell) / (p0 + shell) * math.exp(-2.0 * shell * a * t)
        exact = shell * (1.0 + r) / (1.0 - r)
        assert state[0] == pytest.approx(exact, rel=1e-3)
    assert gas.after_step([shell, volume, 0.0], volume, 0.0, h)[0] == shell


def test_a_valve_opened_by_the_leak_lets_the_next_polytrope_start_where_the_piston_turns():
    """After the gas has leaked down to p_s in mid-stroke (suction valve open, the piston drawing
    back), a piston that turns forward compresses from p_s at the volume where it turned: the
    pressure stays continuous (the ideal cycle's polytrope from v_max would jump to 1.9 bar)."""
    gas = GasCycle.from_parameters(PARAMS)
    volume = 0.6 * gas.v_max
    state = [gas.ps, volume, 1e-6]                            # suction valve open, volume growing
    state = gas.after_step(state, volume + 1e-10, -1e-6, 2e-4)  # turned within the step
    assert gas.pressure_on(state, volume) == pytest.approx(gas.ps, rel=1e-3)
    assert gas.polytrope(volume, True) > 1.5 * gas.ps


def test_a_saved_state_whose_cylinder_gas_does_not_fit_is_refused():
    """set_state checks the gas: three values, a pressure and a volume > 0 (a pressure outside the lines'
    is one the valves hold at the next step: the inputs may have moved since the state was saved)."""
    from compressor.errors import InputError
    from compressor.model import CompressorModel
    model = CompressorModel(PARAMS)
    good = model.get_state()
    for gas, message in (([2e5], "cylinder_gas has 1 values"), ([-2e6, 1e-6, 0.0], "no pressure"),
                         ([2e5, -1e-6, 0.0], "no volume")):
        with pytest.raises(InputError, match=message):
            model.set_state({**good, "cylinder_gas": gas})
    model.set_state(good)


@pytest.mark.parametrize("with_speed, tolerance", [(True, 4e-7), (False, 1e-3)])
def test_per_revolution_mean_speed_is_that_of_the_exact_revolution(with_speed, tolerance):
    """A crank angle with a 10 % speed ripple once per revolution, sampled every 1 ms: theta(t) =
    w t + a sin(w t), so a revolution takes exactly 2 pi / w and its mean speed is w. The cubic
    Hermite of angle and speed misses a passage by at most a w^4 dt^4 / 384 / w (8 ns here: 4e-7 of
    a revolution); the chord by up to a w^2 dt^2 / 8 / w (measured: 1e-7 and 4e-5)."""
    from compressor.results import per_revolution
    w, a = 311.0, 0.1
    t = np.arange(0.0, 0.2, 1e-3)
    series = {"time": t, "crank_angle_total": w * t + a * np.sin(w * t)}
    if with_speed:
        series["crank_speed"] = w * (1.0 + a * np.cos(w * t))
    rows = per_revolution(series, {}, origin=0.5)
    assert len(rows) >= 8
    errors = [abs(r["mean speed"] / w - 1.0) for r in rows]
    assert max(errors) < tolerance
    if not with_speed:
        assert max(errors) > 1e-5   # measurably worse: what the speed samples are for


def test_a_model_that_keeps_one_revolution_holds_the_last_and_goes_back_across_a_revolution():
    """An FMU keeps one completed revolution (compressor_fmu.py): its memory stays flat over a
    long run (one summary row per revolution was kept before, ~32 kB per simulated second)."""
    params = load_parameters("table1")
    every, last = CompressorModel(params), CompressorModel(params, keep_revolutions=1)
    every.advance_to(0.1)
    snap = last.snapshot()
    last.advance_to(0.1)
    assert len(every.revolutions()) >= 4 and last.revolutions() == every.revolutions()[-1:]
    last.restore(snap)   # back across the revolutions completed since
    assert last.revolutions() == []
    last.advance_to(0.1)
    assert last.revolutions() == every.revolutions()[-1:]
    saved = last.get_state()
    again = CompressorModel(params, keep_revolutions=1)
    again.set_state(saved)
    assert again.revolutions() == every.revolutions()[-1:]


def test_the_motor_curve_meets_its_parameters():
    """The Kloss curves against the values they are given (models/table1.toml [motor]): the run
    winding's peak T_b at slip s_b, the locked-rotor torque T_LR at standstill, the start winding's
    peak T_LR (1 / s_bs + s_bs) / 2 at slip s_bs, no torque at synchronous speed, and the current
    relay's cut-out: the start curve below start_cutout_speed, the run curve from it on."""
    m = PARAMS.motor
    motor = InductionMotor.from_parameters(PARAMS)
    sync = m.synchronous_speed
    run_peak = sync * (1.0 - m.breakdown_slip)
    assert motor.torque(run_peak) == pytest.approx(m.breakdown_torque, rel=1e-14)
    for d in (1e-3, -1e-3):   # a maximum: the torque falls on either side
        assert motor.torque(run_peak * (1.0 + d)) < m.breakdown_torque
    assert motor.torque(0.0) == pytest.approx(m.locked_rotor_torque, rel=1e-14)
    start_peak = sync * (1.0 - m.start_breakdown_slip)
    assert start_peak < m.start_cutout_speed
    assert motor.torque(start_peak) == pytest.approx(
        m.locked_rotor_torque * (1.0 / m.start_breakdown_slip + m.start_breakdown_slip) / 2.0, rel=1e-14)
    assert motor.torque(sync) == 0.0
    below, at = motor.torque(math.nextafter(m.start_cutout_speed, 0.0)), motor.torque(m.start_cutout_speed)
    slip = 1.0 - m.start_cutout_speed / sync
    kloss = lambda peak, s_b: 2.0 * peak / (slip / s_b + s_b / slip)   # noqa: E731
    assert at == pytest.approx(kloss(m.breakdown_torque, m.breakdown_slip), rel=1e-14)
    sbs = m.start_breakdown_slip
    assert below == pytest.approx(m.locked_rotor_torque * (1.0 / sbs + sbs) / (slip / sbs + sbs / slip), rel=1e-12)
    assert below != pytest.approx(at, rel=1e-3)   # the relay switches curves there


@pytest.mark.parametrize("engine", ["python", "native"])
def test_the_motor_rotors_unbalance_is_m_e_omega_squared_rotating_with_the_crank_and_its_phase(engine):
    """The unbalance force on the motor node: m e theta'^2 (cos, sin)(theta + phase), from the
    difference of the system's right-hand side with and without the unbalance (both engines)."""
    unbalance, phase = 18e-6, math.radians(40.0)
    changes = {"motor_rotor.unbalance": unbalance, "motor_rotor.unbalance_phase": phase, "integrator.engine": engine}
    with_it = CompressorModel(PARAMS.with_values(changes))
    without = CompressorModel(PARAMS.with_values({**changes, "motor_rotor.unbalance": 0.0}))
    x, v = with_it.state.x.copy(), with_it.state.v.copy()
    x[0], v[0] = 1.1, 290.0   # theta, theta'
    rhs = [m.kernel.equations(x, v)[1] if m.kernel else m.system.equations(0.0, x, v)[1] for m in (with_it, without)]
    sysm = with_it.system
    rows = [12 + d for d in sysm.motor_dofs]   # the shaft equations follow the 12 mechanism rows
    force = rhs[0][rows] - rhs[1][rows]
    expected = unbalance * 290.0 ** 2 * np.array([math.cos(1.1 + phase), math.sin(1.1 + phase)])
    np.testing.assert_allclose(force, expected, rtol=1e-9)
    others = np.delete(rhs[0] - rhs[1], rows)
    assert np.all(others == 0.0)   # on the motor node alone
