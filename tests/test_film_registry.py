"""The films registry: a film theory added through it alone is usable by the whole model.

A toy theory defined here, a centring spring with viscous damping and no film pressure, is
registered, run in the full compressor model on the Python engine, and removed again.
"""
import math
import warnings

import numpy as np
import pytest

from compressor import films, interface, native
from compressor.bearings import BEARING_MODELS, FILM_REGIONS, MODEL_REGIONS, JournalBearing
from compressor.errors import ParameterError
from compressor.films import FilmTheory
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.system import bearing_from_parameters

STIFFNESS = 1.7e7   # N/m: the 85 N preload of table1 at 5 um of the 15 um clearance
DAMPING = 300.0     # N s/m: ~5 % of critical on a journal's ~0.6 kg share of the rotor


class SpringFilm(FilmTheory):
    """F = -k e along the line of centres, and -d W: a spring with damping in the squeeze velocity."""

    description = "toy spring"

    def force_matrix(self, bearing, eps, wr, wt):
        return (-DAMPING, 0.0, 0.0, -DAMPING)

    def polar_force(self, bearing, eps, matrix, wr, wt):
        fr, ft = super().polar_force(bearing, eps, matrix, wr, wt)
        return fr - STIFFNESS * eps * bearing.clearance, ft

    def p_max(self, bearing, eps, wr, wt):
        return 0.0, 0.0

    def pressure(self, bearing, eps, wr, wt, n_circ, n_axial):
        phi = np.linspace(0.0, 2.0 * math.pi, n_circ)
        z = np.linspace(-0.5 * bearing.length, 0.5 * bearing.length, n_axial)
        return phi, z, np.zeros((n_axial, n_circ))


@pytest.fixture
def spring():
    theory = films.register(SpringFilm, "spring", ("dynamic",))
    try:
        yield theory
    finally:
        films.unregister("spring")


def spring_params(engine="python"):
    return load_parameters("table1").with_values({"bearings.model": "spring", "integrator.engine": engine})


def test_the_bundled_theories_and_their_kernel_codes():
    # the contract with the C kernel, which selects its film functions by these codes
    assert {n: films.get(n).kernel_code for n in films.names()} == {"short": 0, "long": 1, "finite": 2}
    assert tuple(BEARING_MODELS) == ("short", "long", "finite")
    assert tuple(FILM_REGIONS) == ("dynamic", "fixed", "reynolds")
    assert MODEL_REGIONS["finite"] == ("dynamic", "reynolds")


def test_journals_settle_where_the_spring_carries_the_preload(spring):
    model = CompressorModel(spring_params())
    assert model.engine == "python"
    # no gas force (cylinder at shell pressure); the journals start at the 85 N equilibrium of the
    # parameter set, then the preload doubles: they must move out to 170 N / k
    model.inputs.use_pressure_input = True
    model.inputs.gas_pressure = model.params.gas.shell_pressure
    # bearings.equilibrium: -k r + (d omega / 2) z x r + P = 0 (the damping's cross-coupled stiffness)
    start, cross = model.outputs(), 0.5 * DAMPING * model.params.operation.initial_speed
    assert start["upper_x"] == pytest.approx(85.0 * STIFFNESS / (STIFFNESS ** 2 + cross ** 2), rel=1e-9)
    assert start["upper_y"] == pytest.approx(85.0 * cross / (STIFFNESS ** 2 + cross ** 2), rel=1e-9)
    preload = 170.0
    model.inputs.preload_x = preload
    theta, x, y, t = [], [], [], 0.0
    while t < 0.06 - 1e-12:   # ~10 time constants 1 / (zeta omega_n) of the spring-mass transient
        t += 2e-4
        model.advance_to(t)
        out = model.outputs()
        theta.append(out["crank_angle_total"])
        x.append([out["upper_x"], out["lower_x"]])
        y.append([out["upper_y"], out["lower_y"]])
    theta, x, y = map(np.array, (theta, x, y))
    last = theta > theta[-1] - 2.0 * math.pi    # the last revolution
    # mean over a revolution: the response to the mechanism's periodic inertia loads (~3 um peak to
    # peak) averages out to ~1e-3 of x; 1 % is 0.1 um, against the 5 um the preload change moves it.
    # The damping's cross-coupled stiffness d omega / 2 shifts x by only (d omega / 2k)^2 ~ 1e-5.
    assert x[last].mean(axis=0) == pytest.approx([preload / STIFFNESS] * 2, rel=1e-2)
    assert np.all(np.abs(y[last].mean(axis=0)) < 1e-2 * preload / STIFFNESS)
    # the film outputs come from the theory: no pressure, the film thickness from the orbit
    assert out["upper_p_max"] == 0.0
    assert out["upper_h_min"] == pytest.approx(15e-6 - math.hypot(out["upper_x"], out["upper_y"]), rel=1e-12)


def test_the_tangent_of_the_theory_is_its_spring_and_its_damping(spring):
    brg = JournalBearing(8e-3, 8e-3, 15e-6, 5e-3, "spring", "dynamic", None, "upper")
    stiffness, damping = brg.jacobian(4e-6, -2e-6, 1e-3, 0.0, 313.0)
    # F = -k r - d (v - (omega / 2) z x r): K = k I - (d omega / 2) J, C = d I
    cross = 0.5 * DAMPING * 313.0
    np.testing.assert_allclose(stiffness, [[STIFFNESS, cross], [-cross, STIFFNESS]], rtol=1e-6)
    np.testing.assert_allclose(damping, [[DAMPING, 0.0], [0.0, DAMPING]], rtol=1e-12, atol=1e-9)


def test_a_theory_without_kernel_code_runs_on_the_python_engine_with_a_warning(spring):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = CompressorModel(spring_params("native"))
    assert model.engine == "python"
    assert "'spring' has no kernel code" in model.kernel_problem
    assert any("'spring' has no kernel code" in str(w.message) for w in caught)
    model.advance_to(1e-3)   # and it runs
    assert model.time == pytest.approx(1e-3)


def test_a_kernel_code_the_kernel_does_not_have_runs_on_the_python_engine_with_a_warning():
    films.register(SpringFilm, "spring", ("dynamic",), kernel_code=7)   # no C file has code 7
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model = CompressorModel(spring_params("native"))
    finally:
        films.unregister("spring")
    assert model.engine == "python"
    assert "the kernel has no film theory 'spring' (kernel code 7" in model.kernel_problem
    assert any("kernel code 7" in str(w.message) for w in caught)


def test_each_kernel_code_selects_its_own_theorys_film_in_c():
    """The C table of theories (films.c, FILM_THEORIES) maps each bundled theory's kernel code to
    that theory's functions: at a whirling state the kernel's film of each theory is the Python
    theory's, and no two theories give the same film (a table entry copied or swapped fails)."""
    state = (6e-6, -4e-6, 2e-3, 1e-3, 300.0)
    found = {}
    for theory in films.bundled():
        regions = [r for r in theory.regions if r != "reynolds"]   # the Reynolds table takes ~70 s to build
        for region in regions:
            bearing = bearing_from_parameters(load_parameters("table1").with_values(
                {"bearings.model": theory.name, "bearings.region": region}), "upper")
            film = native.bearing_values(bearing, *state)[0]
            reference = bearing.film(*state)
            assert film.p_max == pytest.approx(reference.p_max, rel=1e-10)
            assert (film.force_x, film.force_y) == pytest.approx((reference.force_x, reference.force_y), rel=1e-9)
            found[(theory.name, region)] = (film.force_x, film.force_y, film.p_max)
    assert len(set(found.values())) == len(found), found
    # and the codes the kernel was compiled with are the registry's
    reported = {(g, n): o for g, n, o, _ in native.reported_contract(native.load_library()) if g in ("theory", "region")}
    assert reported == {**{("theory", t.name): t.kernel_code for t in films.bundled()},
                        **{("region", r): k for k, r in enumerate(films.REGION_TEXT)}}


def test_the_parameter_checks_and_the_fmu_descriptions_follow_the_registry(spring):
    assert "spring" in BEARING_MODELS and MODEL_REGIONS["spring"] == ("dynamic",)
    with pytest.raises(ParameterError, match="'fixed' does not apply to the spring model"):
        spring_params().with_values({"bearings.region": "fixed"})
    variables = {v.name: v for v in interface.parameters(load_parameters("table1"))}
    assert "4 spring (toy spring)" in variables["bearing_model"].description
    assert variables["bearing_model"].items[-1] == ("spring", "toy spring")   # the FMU's Enumeration item 4
    assert "short, long, finite and spring" in variables["film_region"].description
    films.unregister("spring")
    try:
        assert "spring" not in BEARING_MODELS and "spring" not in MODEL_REGIONS
        with pytest.raises(ParameterError, match=r"bearings.model: must be one of \['short', 'long', 'finite'\]"):
            spring_params()
        with pytest.raises(ParameterError, match="must be one of"):
            JournalBearing(8e-3, 8e-3, 15e-6, 5e-3, "spring")
        assert "spring" not in {v.name: v.description for v in interface.parameters(load_parameters("table1"))}[
            "bearing_model"]
    finally:
        films.register(SpringFilm, "spring", ("dynamic",))   # for the fixture to remove


@pytest.mark.parametrize("args, problem", [
    ((SpringFilm, "short", ("dynamic",)), "registered already"),
    ((SpringFilm, "other", ("dynamic",), 1), "kernel code 1 is 'long'"),
    ((SpringFilm, "other", ("cavitating",)), "needs a line in films.REGION_TEXT"),
    ((object, "other", ("dynamic",)), "not a FilmTheory subclass"),
    ((SpringFilm, "other", ("dynamic",), -1), "kernel_code must be an integer >= 0"),
])
def test_a_registration_that_does_not_fit_is_refused(args, problem):
    with pytest.raises(ValueError, match=problem):
        films.register(*args)
    assert "other" not in films.names()
