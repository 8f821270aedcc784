"""Every speed optimization keeps the results: same numbers as the straightforward way, within the
integrator's tolerance (or exactly where nothing is approximated)."""
import numpy as np
import pytest

from compressor import films
from compressor.bearings import JournalBearing
from compressor.model import CompressorModel
from compressor.native import NativeKernel
from compressor.parameters import load_parameters

PARAMS = load_parameters("table1")


@pytest.mark.parametrize("model", films.names())
def test_film_extremes_equal_the_full_film_result(model):
    b = JournalBearing(8e-3, 8e-3, 15e-6, 0.005, model)
    for state in [(6e-6, 4e-6, 2e-3, -1e-3, 313.0), (-1.1e-5, 3e-6, 0.0, 4e-3, 313.0)]:
        f = b.film(*state)
        assert b.extremes(*state) == (f.h_min, f.p_max)


def test_prebuilt_matrix_blocks_give_the_assembled_system():
    # equations() copies a prebuilt shaft block: compare with an assembly from zeros (paper eq. 13)
    model = CompressorModel(PARAMS)
    model.advance_to(0.005)
    sysm, st = model.system, model.state
    a, _ = sysm.equations(model.time, st.x, st.v)
    cs = sysm.crank_state(st.x, st.v)
    kin = sysm.mechanism.kinematics(cs)
    a_mm, a_mc, _, c_cm, _ = sysm.mechanism.rows(cs, kin, sysm.gas_force(sysm.cylinder_pressure(kin)),
                                                 sysm.torque(cs.dtheta), sysm.polar_inertia)
    expected = np.zeros_like(a)
    expected[:12, :12] = a_mm
    expected[:12, 12 + sysm.crank_dofs] = a_mc
    expected[12:, 12:] = sysm.shaft.rotor.mass
    expected[12 + sysm.crank_dofs, :12] += c_cm
    np.testing.assert_array_equal(a, expected)
    kt, ct = sysm.tangents(model.time, st.x, st.v)
    changed = np.argwhere(np.abs(kt[1:, 1:] - sysm.shaft.rotor.stiffness) > 0)   # only the film adds
    journal = {d for pair in sysm.journal_dofs for d in pair}
    assert {int(i) for i, _ in changed} <= journal


@pytest.mark.parametrize("eps", [0.0, 0.3, 0.95])
def test_integrals_from_zero_equal_the_general_ones(eps):
    from compressor.bearings import film_integrals, integrals_from_zero
    for phi in (0.5, 3.0, 6.0, 8.0):
        np.testing.assert_allclose(integrals_from_zero(eps, phi), film_integrals(eps, 0.0, phi), rtol=1e-12, atol=1e-12)


def test_the_kernels_assembly_after_an_lu_equals_the_assembly_from_the_base():
    """After a completed LU the kernel copies the base matrix over each row's reach only, and after
    an assembly it copies nothing, writing the same entries again (system.c, equations): the matrix
    must be the one assembled over a full copy of the base, bit for bit."""
    model = CompressorModel(PARAMS.replace(integrator__engine="native"))
    model.advance_to(0.012)   # ends on a converged step: the kernel's matrix holds its LU
    kernel, st = model.kernel, model.state
    after_lu, rhs_after_lu = kernel.equations(st.x, st.v)
    fresh = NativeKernel(model.system, model.integrator.control)
    from_base, rhs_from_base = fresh.equations(st.x, st.v)   # its first assembly: over a full copy
    np.testing.assert_array_equal(after_lu, from_base)
    np.testing.assert_array_equal(rhs_after_lu, rhs_from_base)
    kernel.equations(st.x + 1e-3 * model.system.scale, st.v)   # an assembly at another state, then again
    np.testing.assert_array_equal(kernel.equations(st.x, st.v)[0], from_base)
    kernel.solve(st.x + 1e-3 * model.system.scale, st.v)   # an LU at another state, then again
    np.testing.assert_array_equal(kernel.equations(st.x, st.v)[0], from_base)


@pytest.mark.parametrize("engine", ["python", "native"])
@pytest.mark.parametrize("parameter_set", ["table1", "startup"])
def test_one_lu_a_step_converges_to_the_newmark_equation(engine, parameter_set):
    """The corrector factors the matrix of a step's first iterate once and corrects the later
    iterates by the system's residual (integrator.py, integrator.c): its fixed point is still the
    system at the new state. A step taken with a tight tolerance leaves a residual |rhs - A z| below
    1e-9 of |rhs| (running, and from rest on the asperities, where the tangent is taken again)."""
    params = load_parameters(parameter_set).replace(integrator__engine=engine, integrator__tolerance=1e-12,
                                                   integrator__max_iterations=30)
    model = CompressorModel(params)
    model.advance_to(0.004)
    s, gas = model.state, list(model.system.cylinder_gas)
    model.advance_to(s.t + s.h)   # one step, or more where it is rejected
    new = model.state
    assert new.iterations >= 2
    model.system.cylinder_gas[:] = gas   # the step's own gas: that of its start
    a, rhs = model.system.equations(new.t, new.x, new.v)
    assert np.max(np.abs(a @ new.z - rhs)) <= 1e-9 * np.max(np.abs(rhs))
