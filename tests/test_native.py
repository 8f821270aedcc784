"""The compiled Newmark kernel against the Python modules it ports (the reference implementation).

Same algorithm, same inputs: the two may differ only by rounding (operation order in sums and in
the LU), so piece-wise results agree to ~1e-12 and whole runs take the same steps. Tolerances say
how far rounding can carry: the finite film's finite-difference stiffness divides a force
difference by a 1e-6 clearance step (1e-16 / 1e-6 -> ~1e-9 relative).
"""
import math
import warnings

import numpy as np
import pytest

from compressor import films, native
from compressor.bearings import JournalBearing
from compressor.errors import ConvergenceError, InputError, MetalContactError
from compressor.model import CompressorModel
from compressor.results import TRACKED
from compressor.parameters import load_parameters
from compressor.system import bearing_from_parameters

PARAMS = load_parameters("table1")
VARIANTS = {   # name -> parameter changes; each runs the same algorithm both ways
    "short dynamic": {},
    "long dynamic": {"bearings__model": "long"},
    "long fixed": {"bearings__model": "long", "bearings__region": "fixed"},
    "finite dynamic": {"bearings__model": "finite"},
    "short fixed heun": {"bearings__region": "fixed", "integrator__predictor": "heun",   # the paper's scheme
                         "integrator__max_step": 2e-5, "integrator__error_tolerance": 0.0,
                         "integrator__contact_damping": 0.0, "shaft__reduction": "full"},
    "short capped steps": {"integrator__error_tolerance": 0.0, "integrator__max_step": 5e-5},
    # a thin oil: the journals ride their asperities at speed, with a boundary film's shear strength
    # (table1 has none): the contact's friction, its area and their slopes in both engines
    "thin oil with shear strength": {"bearings__viscosity": 5e-5, "bearings__upper_boundary_shear_strength": 2e6,
                                     "bearings__lower_boundary_shear_strength": 2e6},
}


def states(count, seed=1):
    """Journal states (x, y, vx, vy, omega) across the clearance of 15 um, eps 0.02..0.97."""
    rng = np.random.default_rng(seed)
    eps = rng.uniform(0.02, 0.97, count)
    angle = rng.uniform(0, 2 * math.pi, count)
    vel = rng.normal(0.0, 5e-3, (count, 2))
    omega = rng.uniform(0.0, 330.0, count)
    c = 15e-6
    return [(e * c * math.cos(a), e * c * math.sin(a), vx, vy, w)
            for e, a, (vx, vy), w in zip(eps, angle, vel, omega)]


def contact_states(count, seed=2):
    """Journal states on table1's asperities (sigma = 0.2 um): h_min / sigma from 5.9 down to -5,
    past the film's eccentricity limit (0.995) and past eccentricity 1."""
    rng = np.random.default_rng(seed)
    eps = 1.0 - rng.uniform(-5.0, 5.9, count) * 0.2e-6 / 15e-6
    angle = rng.uniform(0, 2 * math.pi, count)
    vel = rng.normal(0.0, 5e-3, (count, 2))
    omega = rng.uniform(0.0, 330.0, count)
    return [(e * 15e-6 * math.cos(a), e * 15e-6 * math.sin(a), vx, vy, w)
            for e, a, (vx, vy), w in zip(eps, angle, vel, omega)]


SLOW_FILMS = {("finite", "reynolds")}   # its table takes ~70 s to build


@pytest.mark.parametrize("model, region", [
    pytest.param(name, region, marks=[pytest.mark.slow] if (name, region) in SLOW_FILMS else [])
    for name in films.names() for region in films.get(name).regions
    if films.get(name).kernel_code is not None])   # every theory and region the kernel has
def test_film_force_tangents_and_extremes_equal_the_python_bearing(model, region):
    brg = bearing_from_parameters(PARAMS.with_values({"bearings.model": model, "bearings.region": region}), "upper")
    for st in states(200) + contact_states(20):
        film, k, c, slopes = native.bearing_values(brg, *st)
        ref = brg.film(*st)
        ref_k, ref_c = brg.jacobian(*st)
        # the film force's scale before its parts cancel: the damping times the squeeze velocity W
        # (a force near zero out of large opposite pressures keeps the rounding of the parts)
        x, y, vx, vy, omega = st
        squeeze = math.hypot(vx + 0.5 * omega * y, vy - 0.5 * omega * x)
        scale_f = max(math.hypot(ref.force_x, ref.force_y), np.max(np.abs(ref_c)) * squeeze, 1e-12)
        # long dynamic: the arc's end is a root found to 1e-13 rad, the rest is closed form
        # (and at the film's eccentricity limit, 0.995, that root moves the force and the damping
        # by ~1e-10, measured 3.9e-10 for the damping of long dynamic)
        wall = math.hypot(*st[:2]) > 0.99 * 15e-6
        # near a double root of the long dynamic arc's end, Newton is linear and the two engines stop
        # on either side of it (measured 5.7e-10 of the scale at one state of 220, 1e-14 elsewhere)
        loose = wall or (model, region) == ("long", "dynamic")
        force_tolerance = (1e-9 if loose else 1e-10) * scale_f
        assert math.hypot(film.force_x - ref.force_x, film.force_y - ref.force_y) <= force_tolerance
        assert np.max(np.abs(c - ref_c)) <= (1e-9 if loose else 1e-12) * np.max(np.abs(ref_c))
        if brg.theory.force_matrix_slope(brg, 0.5, 1e-3, 0.0) is not None:
            # the same closed form in both engines: rounding (measured 1e-15), and long dynamic's arc
            # end near its double root (measured 2.5e-8 of the stiffness at one state)
            assert np.max(np.abs(k - ref_k)) <= (1e-7 if (model, region) == ("long", "dynamic") else 1e-12) \
                * np.max(np.abs(ref_k))
        else:
            # forward differences over 1e-6 c: the two forces' difference over the step, so 1e-4 at
            # the wall (measured 4e-6), and at most twice the force's tolerance over the step
            step = brg.STIFFNESS_STEP * brg.clearance
            assert np.max(np.abs(k - ref_k)) <= max((1e-4 if wall else 1e-6) * max(np.max(np.abs(ref_k)), 1.0),
                                                    2.0 * force_tolerance / step)
        assert film.eccentricity == pytest.approx(ref.eccentricity, rel=1e-15)
        assert film.h_min == pytest.approx(ref.h_min, rel=1e-13)
        assert film.p_max == pytest.approx(ref.p_max, rel=1e-11, abs=1e-6)
        # the friction torque: the Couette term plus e F_t / 2, the film force's rounding
        assert film.friction_torque == pytest.approx(ref.friction_torque, rel=1e-9, abs=1e-15)
        for name in ("contact_force", "contact_pressure", "film_parameter", "contact_friction_torque"):
            assert getattr(film, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-300), name
        assert slopes == pytest.approx(brg.friction_slopes(st[0], st[1], st[4]), rel=1e-12, abs=1e-300)


@pytest.mark.parametrize("shear_strength", [0.0, 2e6])
def test_the_asperity_contact_and_its_friction_equal_the_python_bearing(shear_strength):
    """On the asperities (h_min / sigma 5.9 .. -5), with a boundary film's shear strength or none:
    the contact force, pressure, friction torque and the friction's slopes in omega and in the
    journal position (the corrector's tangent) of both engines."""
    brg = bearing_from_parameters(PARAMS.with_values({"bearings.upper_boundary_shear_strength": shear_strength}), "upper")
    for st in contact_states(60, seed=5):
        film, _, _, slopes = native.bearing_values(brg, *st)
        ref = brg.film(*st)
        for name in ("contact_force", "contact_pressure", "film_parameter", "contact_friction_torque"):
            assert getattr(film, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-300), name
        assert slopes == pytest.approx(brg.friction_slopes(st[0], st[1], st[4]), rel=1e-12, abs=1e-300)


def test_seizure_and_smooth_contact_are_reported_as_by_the_python_bearing():
    rough = bearing_from_parameters(PARAMS, "lower")             # sigma = 0.2 um, seizure at 2 GPa
    smooth = JournalBearing(8e-3, 8e-3, 15e-6, 5e-3, "short", "dynamic", None, "lower")
    # h / sigma = -7: beyond the hardness; -9: below the contact model's table; smooth at eccentricity 1
    for brg, x in ((rough, 15e-6 + 1.4e-6), (rough, 15e-6 + 1.8e-6), (smooth, 15e-6)):
        with pytest.raises(MetalContactError) as ref:
            brg.force(x, 0.0, 0.0, 0.0, 300.0)
        with pytest.raises(MetalContactError) as got:
            native.bearing_values(brg, x, 0.0, 0.0, 0.0, 300.0)
        assert type(got.value) is type(ref.value) and str(got.value) == str(ref.value)


@pytest.fixture(scope="module")
def mid_run():
    """A Python-engine model 25 ms into the run: crank centre and journals moving."""
    model = CompressorModel(PARAMS.replace(integrator__engine="python"))
    model.advance_to(0.025)
    return model


def test_global_matrix_and_right_hand_side_equal_system_py(mid_run):
    sysm, s = mid_run.system, mid_run.state
    kernel = native.NativeKernel(sysm, mid_run.integrator.control)
    a_ref, rhs_ref = sysm.equations(s.t, s.x, s.v)
    a, rhs = kernel.equations(s.x, s.v)
    assert np.max(np.abs(a - a_ref)) <= 1e-12 * np.max(np.abs(a_ref))
    # the shaft rows sum K q (~1e4 N per term) down to ~N: rounding of the order of the terms
    assert np.max(np.abs(rhs - rhs_ref)) <= 1e-13 * np.max(np.abs(sysm._stiff)) * np.max(np.abs(s.x[1:]))
    # the banded LU with zero skipping solves the kernel's own system as LAPACK does (cond ~1e8)
    z_ref = np.linalg.solve(a, rhs)
    z = kernel.solve(s.x, s.v)
    assert np.max(np.abs(z - z_ref)) <= 1e-12 * np.max(np.abs(z_ref))
    backward = np.abs(a @ z - rhs) / (np.abs(a).sum(axis=1) * np.max(np.abs(z)) + np.abs(rhs))
    assert backward.max() < 1e-16


def test_implicit_scipy_methods_converge_on_the_kernel_as_on_numpy():
    # The elastic terms of a shaft row reach 6e5 N and cancel to ~1 N. Summed plainly over the
    # whole motion, their rounding (~1e-10 N) makes the kernel's right-hand side rough where numpy's
    # BLAS matvec is not, and scipy's BDF, whose Jacobians are finite differences, needs more
    # evaluations: 3.8 million against 17 000 over 60 ms (measured). The kernel sums over the motion
    # off the journals' rigid line (system.c, equations): 3 728 against numpy's 2 856 here.
    from scipy.integrate import solve_ivp
    model = CompressorModel(PARAMS)
    sysm, kernel = model.system, model.kernel
    x0, v0 = sysm.initial_conditions()
    n = len(x0)

    def python_rhs(t, y):
        a, b = sysm.equations(t, y[:n], y[n:])
        return np.concatenate((y[n:], np.linalg.solve(a, b)[sysm.accel_index]))

    def kernel_rhs(t, y):
        return np.concatenate((y[n:], kernel.solve(y[:n], y[n:])[sysm.accel_index]))

    atol = np.concatenate((sysm.scale, sysm.scale * 1e3)) * 1e-4
    counts = [solve_ivp(f, (0.0, 0.01), np.concatenate((x0, v0)), method="BDF", rtol=1e-4, atol=atol).nfev
              for f in (python_rhs, kernel_rhs)]
    # BDF's count swings by tens of percent with last-bit changes of the parameters (measured 0.95x
    # and 1.31x of numpy's on table1 before and after its decimal values converted exactly); the
    # plainly summed kernel it guards against needed 200x
    assert counts[1] <= 2.0 * counts[0], counts


def run_both(changes, t_end=0.03, samples=30):
    """Outputs at `samples` times and revolutions, for the Python and the native engine."""
    runs = {}
    for engine in ("python", "native"):
        model = CompressorModel(PARAMS.replace(integrator__engine=engine, **changes))
        assert model.engine == engine
        outs = []
        for k in range(1, samples + 1):
            model.advance_to(t_end * k / samples)
            outs.append(model.outputs())
        runs[engine] = (outs, model.revolutions(), model.state, model.tracker)
    return runs


# a whole run: 30 ms, 30 samples; the paper's predictor lands far from the solution
# (integrator.py), and undamped on the asperities it cycles (its upper journal reaches them at
# ~9 ms): there the engines' last-bit differences grow to ~1e-6, so that variant runs to 8 ms
RUN_END = {"short fixed heun": 0.008}


@pytest.mark.parametrize("variant", VARIANTS)
def test_whole_runs_take_the_same_steps_and_give_the_same_outputs(variant):
    tolerance = 1e-8
    t_end = RUN_END.get(variant, 0.03)
    runs = run_both(VARIANTS[variant], t_end=t_end, samples=round(1000 * t_end))
    (po, prevs, ps, ptr), (no, nrevs, ns, ntr) = runs["python"], runs["native"]
    assert (ns.steps, ns.rejected) == (ps.steps, ps.rejected)
    for name in po[0]:
        ref = np.array([o[name] for o in po])
        got = np.array([o[name] for o in no])
        assert np.max(np.abs(got - ref)) <= tolerance * max(np.max(np.abs(ref)), 1e-30), name
    assert len(nrevs) == len(prevs)
    for r_py, r_c in zip(prevs, nrevs):
        for key in r_py:
            assert r_c[key] == pytest.approx(r_py[key], rel=tolerance, abs=1e-300), key
    # the revolution in progress (the only one of a run shorter than a revolution, 20 ms)
    for slot in TRACKED:
        assert getattr(ntr, slot.name) == pytest.approx(getattr(ptr, slot.name), rel=tolerance, abs=1e-300), slot.name


def test_a_run_is_long_enough_to_complete_revolutions():
    runs = run_both({}, t_end=0.045, samples=3)
    assert len(runs["native"][1]) >= 2   # the revolution rows above were compared, not empty


def test_failures_raise_the_python_engines_exceptions():
    # 6000 bar in the cylinder (a 250 kN piston force) presses the upper journal onto its asperities
    # beyond a seizure limit of 5 MPa within the first millisecond (measured 5.6 MPa at 1 ms)
    overload = {"use_pressure_input": True, "gas_pressure": 6e8}
    seizing = {"bearings__upper_seizure_pressure": 5e6}
    # one corrector iteration can never meet the tolerance: rejected down to min_step
    stuck = {"integrator__max_iterations": 1, "integrator__min_step": 1e-6}
    for changes, inputs, error in ((seizing, overload, MetalContactError), (stuck, {}, ConvergenceError)):
        messages = {}
        for engine in ("python", "native"):
            model = CompressorModel(PARAMS.replace(integrator__engine=engine, **changes))
            for key, value in inputs.items():
                setattr(model.inputs, key, value)
            before = model.state
            with pytest.raises(error) as info:
                model.advance_to(0.01)
            assert model.state is before   # a failed advance changes nothing
            messages[engine] = str(info.value)
        if error is MetalContactError:
            assert messages["native"] == messages["python"]
            assert messages["native"].startswith("upper: seizure at film parameter h_min/sigma")
        else:   # the message names the smallest step and the last corrector change
            assert messages["native"].split("(last change")[0] == messages["python"].split("(last change")[0]
            assert messages["native"].startswith("step rejected down to")


def test_saved_state_continues_bit_identically_and_across_engines():
    a = CompressorModel(PARAMS)
    a.advance_to(0.012)
    saved = a.get_state()
    a.advance_to(0.02)
    b = CompressorModel(PARAMS)
    b.set_state(saved)
    b.advance_to(0.02)
    assert np.array_equal(a.state.x, b.state.x) and a.outputs() == b.outputs()
    c = CompressorModel(PARAMS.replace(integrator__engine="python"))
    c.set_state(saved)
    c.advance_to(0.02)
    assert np.max(np.abs(c.state.x[1:] - a.state.x[1:])) < 1e-9 * PARAMS.bearings.upper_clearance


def test_without_a_usable_kernel_the_model_warns_and_runs_the_python_engine(monkeypatch):
    def unavailable():
        raise native.KernelUnavailable("no C compiler (test)")
    monkeypatch.setattr("compressor.native.load_library", unavailable)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = CompressorModel(PARAMS)
    assert model.engine == "python" and "no C compiler (test)" in model.kernel_problem
    assert any("Python integrator" in str(w.message) for w in caught)
    model.advance_to(1e-3)
    assert model.time == pytest.approx(1e-3)


def test_kernel_build_names_the_binary_by_its_source_and_reports_a_failing_compiler(tmp_path, monkeypatch):
    stale = tmp_path / "newmark_kernel-0123456789abcdef.so"   # a binary of an earlier source
    stale.write_bytes(b"old")
    built = native.build_kernel(tmp_path)
    assert built.name == native.library_name() and built.stat().st_size > 0
    assert list(tmp_path.iterdir()) == [built]   # the stale one removed, no temporary file left
    monkeypatch.setenv("CC", "false")
    with pytest.raises(native.KernelUnavailable, match="compiling newmark_kernel.c failed"):
        native.build_kernel(tmp_path / "broken")


def test_revolutions_come_back_the_same_when_the_row_buffer_fills_mid_advance(monkeypatch):
    whole = CompressorModel(PARAMS)
    whole.advance_to(0.07)
    monkeypatch.setattr(native, "MAX_ROWS", 1)   # every completed revolution returns to Python
    chunked = CompressorModel(PARAMS)
    chunked.advance_to(0.07)
    assert len(whole.revolutions()) >= 3
    assert chunked.revolutions() == whole.revolutions()
    assert np.array_equal(chunked.state.x, whole.state.x)


def test_a_state_of_another_mesh_or_with_a_nan_is_refused_by_both_engines():
    coarse = CompressorModel(PARAMS.replace(shaft__max_element_length=0.2))
    saved = coarse.get_state()
    for engine in ("python", "native"):
        model = CompressorModel(PARAMS.replace(integrator__engine=engine))
        with pytest.raises(InputError, match="saved with another shaft mesh"):
            model.set_state(saved)
        state = model.get_state()
        i = 1 + model.system.journal_dofs[0][0]
        state["integrator"]["v"][i] = math.nan
        with pytest.raises(InputError, match="not finite in integrator.v"):
            model.set_state(state)
        for entry, path in (("tracker.rev_h_min", ("tracker", "rev_h_min")), ("step_h_min", ("step_h_min",)), ("t0", ())):
            bad = model.get_state()
            if path:   # a NaN where +inf (no film seen yet) would be legal
                holder = bad
                for key in path:
                    holder = holder[key]
                holder[0] = math.nan
            else:
                bad["t0"] = math.nan
            with pytest.raises(InputError, match=f"not finite in {entry}"):
                model.set_state(bad)
        model.advance_to(1e-3)   # the model kept its own state
        assert math.isfinite(model.outputs()["upper_x"])


def test_many_film_evaluations_in_one_call_equal_single_ones():
    brg = bearing_from_parameters(PARAMS.with_values({"bearings.model": "finite"}), "upper")
    sts = states(20, seed=4) + contact_states(5)
    many = native.bearing_values_many(brg, sts)
    for row, st in zip(many, sts):
        film, k, c, slopes = native.bearing_values(brg, *st)
        assert np.array_equal(row, np.concatenate((film, k.ravel(), c.ravel(), slopes)))
