"""The Craig-Bampton reduced shaft (shaft.reduction = "craig_bampton") against the full FE shaft.

Golden tests against our own full model; the tolerances are those of the convergence table in
docs/model.md ("Reduced shaft (Craig-Bampton)", made by benchmarks/shaft_reduction.py). Whole
runs take fixed steps, so that full and reduced take the same steps and the difference is the
reduction's (with adaptive steps rounding alone changes the step sequence: even the reduction
to all interior DOFs differs by up to 2e-2 in a start-up revolution's lower p_max).
"""
import math

import numpy as np
import pytest

from compressor.errors import InputError, ParameterError
from compressor.model import CompressorModel
from compressor.parameters import load_parameters
from compressor.rotor import ReducedRotor, shaft_from_parameters

MODES = 6           # the recommended number of fixed-interface modes (docs/model.md)
ALL = 28            # every interior DOF of table1's mesh: the full model in other coordinates
FIXED = {"integrator.initial_step": 1e-5, "integrator.max_step": 1e-5, "integrator.step_growth": 1.0,
         "integrator.error_tolerance": 0.0}
T_END = 0.12        # s: 5 revolutions of the start-up


FULL = {"shaft.reduction": "full"}


def reduced(modes=MODES, **changes):
    return {"shaft.reduction": "craig_bampton", "shaft.fixed_interface_modes": modes, **changes}


def shafts(modes=MODES):
    params = load_parameters("table1")
    return shaft_from_parameters(params.with_values(FULL)), shaft_from_parameters(params.with_values(reduced(modes)))


def journal_dofs(shaft):
    return [shaft.rotor.dof(n, d) for n in (shaft.lower_node, shaft.upper_node) for d in (0, 1)]


@pytest.mark.parametrize("speed", [0.0, 313.0])
def test_natural_frequencies_below_5_khz_are_within_half_a_percent_of_the_full_shafts(speed):
    full, cb = shafts()
    for support in ("held", "springs"):   # journals held, or on film-like springs (test_rotor.py)
        kwargs = [{"fixed_dofs": journal_dofs(s)} if support == "held" else
                  {"support_stiffness": {dof: 5e7 for dof in journal_dofs(s)}} for s in (full, cb)]
        ref, _ = full.rotor.natural_frequencies(speed, **kwargs[0])
        got, _ = cb.rotor.natural_frequencies(speed, **kwargs[1])
        # the modes below 5 kHz lead the list (by |eigenvalue|; overdamped FE modes come last)
        count = int(np.argmax(ref >= 5000.0))
        assert count >= 6, support    # three x/y pairs at least
        np.testing.assert_allclose(got[:count], ref[:count], rtol=5e-3, err_msg=support)
        np.testing.assert_allclose(got[:count], ref[:count], rtol=2e-4, err_msg=support)   # the table's


def test_all_interior_modes_is_the_full_shaft_in_other_coordinates():
    full, cb = shafts(ALL)
    r = cb.rotor
    assert r.ndof == full.rotor.ndof
    t = r.transformation
    for reduced_matrix, full_matrix in ((r.mass, full.rotor.mass), (r.stiffness, full.rotor.stiffness),
                                        (r.gyroscopic, full.rotor.gyroscopic)):
        scale = np.max(np.abs(full_matrix))
        np.testing.assert_allclose(reduced_matrix, t.T @ full_matrix @ t, atol=1e-9 * scale)
    np.testing.assert_array_equal(r.damping, full.rotor.stiffness_damping * r.stiffness)   # D = b K exactly
    ref, _ = full.rotor.natural_frequencies(0.0, fixed_dofs=journal_dofs(full))
    got, _ = r.natural_frequencies(0.0, fixed_dofs=journal_dofs(cb))
    np.testing.assert_allclose(got[:12], ref[:12], rtol=1e-9)


def test_matrices_have_the_craig_bampton_form_and_stay_banded():
    _, cb = shafts()
    r = cb.rotor
    m = r.modal
    assert m.sum() == MODES and r.ndof == 16 + MODES     # 4 boundary nodes of 4 DOFs each
    np.testing.assert_array_equal(r.mass[np.ix_(m, m)], np.eye(MODES))
    np.testing.assert_allclose(r.stiffness[np.ix_(m, m)], np.diag((2 * math.pi * r.modal_frequencies) ** 2), rtol=1e-14)
    assert not np.any(r.stiffness[np.ix_(m, ~m)])   # fixed-interface modes: no stiffness coupling
    assert np.array_equal(r.mass, r.mass.T) and np.array_equal(r.gyroscopic, -r.gyroscopic.T)
    assert np.all(np.diff(r.modal_frequencies[::2]) != 0) and np.all(r.modal_frequencies < 40e3)
    # ordered along the shaft: no row reaches further than its neighbouring boundary nodes
    rows, cols = np.nonzero((r.mass != 0) | (r.stiffness != 0) | (r.gyroscopic != 0))
    assert np.max(np.abs(rows - cols)) <= 8 + MODES


def test_a_rigid_line_has_zero_modal_coordinates_and_no_elastic_force():
    full, cb = shafts()
    z = full.rotor.z
    line = np.zeros(full.rotor.ndof)
    line[0::4], line[1::4] = 3e-6 + 2e-5 * z, -1e-6 + 5e-5 * z      # x, y along the shaft
    line[2::4], line[3::4] = -5e-5, 2e-5                             # rot_x = -dy/dz, rot_y = dx/dz
    q = cb.rotor.rigid_coordinates(line)
    assert not np.any(q[cb.rotor.modal])
    np.testing.assert_allclose(cb.rotor.expand(q), line, rtol=0, atol=1e-12 * np.max(np.abs(line)))
    assert np.max(np.abs(cb.rotor.stiffness @ q)) < 1e-9 * np.max(np.abs(cb.rotor.stiffness)) * np.max(np.abs(q))


def test_the_initial_state_is_the_full_models_at_the_physical_nodes():
    full = CompressorModel(load_parameters("table1", overrides=FULL))
    cb = CompressorModel(load_parameters("table1", overrides=reduced()))
    rotor = cb.system.shaft.rotor
    np.testing.assert_array_equal(rotor.expand(cb.state.x[1:])[[rotor.full.dof(n, d) for n in rotor.boundary_nodes
                                                                 for d in range(4)]],
                                  full.state.x[1:][[full.system.shaft.rotor.dof(n, d) for n in rotor.boundary_nodes
                                                    for d in range(4)]])
    assert not np.any(cb.state.x[1:][rotor.modal])
    for name in ("crank_center_x", "crank_center_y", "crank_tilt_x", "crank_tilt_y", "upper_x", "lower_y"):
        assert cb.outputs()[name] == full.outputs()[name], name


def runs(model, modes_list):
    """Per-revolution rows of fixed-step runs to T_END: the full shaft (None) and each mode count."""
    out = {}
    for modes in modes_list:
        changes = {"bearings.model": model, **FIXED, **(FULL if modes is None else reduced(modes))}
        m = CompressorModel(load_parameters("table1", overrides=changes))
        assert m.engine == "native"
        m.advance_to(T_END)
        out[modes] = m
    return out


# the table's fixed-step errors of MODES modes, rounded up (h_min <= 2.6e-7, upper p_max <= 5.4e-5;
# lower p_max 8.5e-5 after 0.3 s, up to 4e-4 in the start-up revolutions run here)
TOLERANCE = {"upper_h_min": 1e-6, "lower_h_min": 1e-6, "upper_p_max": 1e-4, "lower_p_max": 1e-3}


@pytest.mark.parametrize("model", ["short", "long", "finite"])
def test_per_revolution_film_extremes_equal_the_full_shafts_within_the_tables_error(model):
    models = runs(model, (None, MODES) if model != "short" else (None, MODES, ALL))
    ref = models[None].revolutions()
    assert len(ref) >= 4
    for modes, m in models.items():
        revs = m.revolutions()
        assert len(revs) == len(ref)
        for key, tol in TOLERANCE.items():
            err = max(abs(r[key] / f[key] - 1.0) for r, f in zip(revs, ref))
            assert err <= (tol if modes == MODES else 1e-6), (modes, key, err)
        crank = (m.outputs()["crank_center_x"], models[None].outputs()["crank_center_x"])
        assert crank[0] == pytest.approx(crank[1], rel=1e-4, abs=1e-9), modes


def test_the_python_and_the_native_engine_agree_on_the_reduced_shaft():
    # as tests/test_native.py compares them on the full shaft: same steps, outputs to 1e-8
    out = {}
    for engine in ("python", "native"):
        m = CompressorModel(load_parameters("table1", overrides=reduced(**{"integrator.engine": engine})))
        assert m.engine == engine
        samples = []
        for k in range(1, 16):
            m.advance_to(0.002 * k)
            samples.append(m.outputs())
        out[engine] = (samples, m.state)
    (po, ps), (no, ns) = out["python"], out["native"]
    assert (ns.steps, ns.rejected) == (ps.steps, ps.rejected)
    for name in po[0]:
        ref = np.array([o[name] for o in po])
        got = np.array([o[name] for o in no])
        assert np.max(np.abs(got - ref)) <= 1e-8 * max(np.max(np.abs(ref)), 1e-30), name


@pytest.mark.parametrize("changes, says", [
    ({"shaft.fixed_interface_modes": -2}, "shaft.fixed_interface_modes: must be a non-negative integer"),
    ({"shaft.reduction": "guyan"}, "shaft.reduction: must be one of ['full', 'craig_bampton']"),
    (reduced(30), "shaft.fixed_interface_modes: 30 modes asked, but the shaft mesh has only 28 interior DOFs"),
    (reduced(3), "shaft.fixed_interface_modes must be even"),
    (reduced(2.5), "shaft.fixed_interface_modes: must be a non-negative integer"),
])
def test_a_bad_reduction_is_refused_naming_the_key(changes, says):
    with pytest.raises(ParameterError) as info:
        load_parameters("table1", overrides=changes)
    assert says in str(info.value)


def test_a_coarser_mesh_allows_fewer_modes_and_the_recommended_reduction_is_the_default():
    params = load_parameters("table1")
    assert (params.shaft.reduction, params.shaft.fixed_interface_modes) == ("craig_bampton", MODES)
    with pytest.raises(ParameterError, match="only 12 interior DOFs"):   # 40 mm elements: nodes at 0, 100, 160 mm
        params.with_values(reduced(14, **{"shaft.max_element_length": 0.04}))
    assert shaft_from_parameters(params.with_values(reduced(0))).rotor.ndof == 16
    with pytest.raises(ValueError, match="interior to the reduced shaft"):
        shaft_from_parameters(params.with_values(reduced())).rotor.dof(0, 0)
    with pytest.raises(ValueError, match="even number"):
        ReducedRotor(shaft_from_parameters(params.with_values(FULL)).rotor, [2, 4, 8, 9], 5)


def test_a_state_of_the_full_shaft_is_refused_by_the_reduced_model():
    saved = CompressorModel(load_parameters("table1", overrides=FULL)).get_state()
    for engine in ("python", "native"):
        model = CompressorModel(load_parameters("table1", overrides=reduced(**{"integrator.engine": engine})))
        with pytest.raises(InputError, match="another shaft mesh or reduction"):
            model.set_state(saved)


def test_a_reduced_state_of_another_mesh_is_refused():
    """A reduced shaft has 16 + modes coordinates on any mesh: the state carries its mesh."""
    saved = CompressorModel(load_parameters("table1", overrides=reduced(**{"shaft.max_element_length": 0.04}))).get_state()
    model = CompressorModel(load_parameters("table1", overrides=reduced()))
    assert len(saved["integrator"]["x"]) == len(model.get_state()["integrator"]["x"])
    with pytest.raises(InputError, match="another shaft mesh or reduction"):
        model.set_state(saved)
