"""The refrigerant tables (compressor.refrigerants) against CoolProp, their reference: properties,
derivatives, inverses, the domain's errors, and the cache.

The reference at a state (rho, u) is CoolProp's equation of state itself: T by Newton on CoolProp's
u(rho, T) with the phase imposed as gas (so a state on the dew line is the vapour's, as the table's
nodes are), then every property at (rho, T). States are drawn in the table's coordinates (xi = ln rho,
x the normalised superheat), so that a state near the dew line is inside the table.
"""
import math
import subprocess
import sys

import numpy as np
import pytest

CoolProp = pytest.importorskip("CoolProp")

from compressor import refrigerants  # noqa: E402
from compressor.errors import CompressorError, InputError  # noqa: E402
from compressor.refrigerants import PropertyRangeError  # noqa: E402

NAMES = refrigerants.bundled()
PROPERTIES = ("p", "T", "h", "s", "c", "mu", "conductivity")
# relative tolerances; the worst errors measured (80 x 60 nodes; >= 4000 states per fluid: random,
# x = 1e-6, x = 0.01, x in [0, 0.02], x = 1, within 0.3 of both density ends):
#          p       T       h       s       c       mu      lambda
# R134a  1.3e-5  1.7e-6  6.0e-7  1.9e-6  2.3e-5  2.3e-5  1.6e-4
# R600a  1.4e-5  3.3e-6  8.9e-7  3.1e-6  2.8e-5  1.5e-5  3.6e-5
# R290   2.3e-5  3.8e-6  1.7e-6  4.9e-6  2.8e-5  1.9e-5  7.2e-5
TOLERANCE = {"p": 1e-4, "T": 2e-5, "h": 1e-5, "s": 2e-5, "c": 1e-4, "mu": 1e-4, "conductivity": 1e-3}


@pytest.fixture(scope="module", params=NAMES)
def fluid(request):
    """(table, a CoolProp AbstractState of the fluid with the phase imposed as gas)."""
    table = refrigerants.table(request.param)
    gas = CoolProp.AbstractState("HEOS", refrigerants.FLUIDS[request.param])
    gas.specify_phase(CoolProp.iphase_gas)
    return table, gas


def _reference(gas, rho, u, temperature):
    """CoolProp's properties (PROPERTIES) at (rho, u), from a first temperature guess (K)."""
    for _ in range(30):
        gas.update(CoolProp.DmassT_INPUTS, rho, temperature)
        miss = gas.umass() - u
        if abs(miss) <= 1e-12 * abs(u):
            break
        temperature -= miss / gas.cvmass()
    return {"p": gas.p(), "T": gas.T(), "h": gas.hmass(), "s": gas.smass(), "c": gas.speed_sound(),
            "mu": gas.viscosity(), "conductivity": gas.conductivity()}


def _at(table, xi, x):
    """(rho, u) at the table's coordinates (xi, x)."""
    rho = math.exp(xi)
    return rho, table.internal_energy(rho, x)


def _states(table, seed=1):
    """Named sets of (xi, x): random over the domain, near the dew line, at T_MAX, near the density ends."""
    rng = np.random.default_rng(seed)
    lo, hi = table.xi_min, math.log(table.rho_max)
    line = np.linspace(lo, hi, 400)
    ends = np.concatenate([rng.uniform(lo, lo + 0.3, 500), rng.uniform(hi - 0.3, hi, 500)])
    return {"random": (rng.uniform(lo, hi, 2000), rng.uniform(0.0, 1.0, 2000)),
            "x = 1e-6": (line, np.full(400, 1e-6)),
            "x = 0.01": (line, np.full(400, 0.01)),
            "x in [0, 0.02]": (rng.uniform(lo, hi, 1000), rng.uniform(0.0, 0.02, 1000)),
            "x = 1 (T_MAX)": (line, np.full(400, 1.0)),
            "density ends": (ends, rng.uniform(0.0, 1.0, 1000))}


def test_properties_agree_with_coolprop_over_the_domain(fluid):
    """p, T, h, s, c within 1e-4 and mu, lambda within 1e-3 of CoolProp at 2000 random states, along
    x = 1e-6 and x = 0.01, in x in [0, 0.02], along T_MAX and near both density ends (worst errors
    measured in TOLERANCE's comment: p 2.3e-5, the first x interval at rho_min). Catches a wrong
    padding, weight, node offset, grid step (n_x for n_x - 1) or a table built with other limits."""
    table, gas = fluid
    worst = {}
    for where, (xis, xs) in _states(table).items():
        for xi, x in zip(xis, xs):
            rho, u = _at(table, xi, x)
            state = table.state(rho, u)
            reference = _reference(gas, rho, u, state.T)
            for key in PROPERTIES:
                error = abs(getattr(state, key) / reference[key] - 1.0)
                if error > worst.get(key, (0.0,))[0]:
                    worst[key] = (error, where, rho, x)
    failed = {key: w for key, w in worst.items() if w[0] > TOLERANCE[key]}
    assert not failed, f"{table.name}: beyond tolerance (error, where, rho, x): {failed}"


def test_the_nodes_are_reproduced_exactly(fluid):
    """At a node the interpolant is the node's value: T and s there equal the built array's (catches a
    stencil read one node off)."""
    table, _ = fluid
    for k, j in ((0, 0), (5, 7), (table.n_rho - 1, table.n_x - 1), (table.n_rho - 1, 0), (0, table.n_x - 1)):
        rho = math.exp(table.xi_min + k * table.dxi)
        u_g, u_top = table.u_g[k + 1], table.u_top[k + 1]
        state = table.state(rho, u_g + j / (table.n_x - 1) * (u_top - u_g))
        assert state.T == pytest.approx(table.values[k + 1, j + 1, 1], rel=1e-13)
        assert state.s == pytest.approx(table.values[k + 1, j + 1, 2], rel=1e-12)


def test_the_dew_line_agrees_with_coolprops_saturated_vapour(fluid):
    """The table's u_g(rho) within 1e-4 of u_top - u_g of CoolProp's saturated vapour (measured 2.2e-5)
    and dew_temperature(p) within 2 mK of CoolProp's (measured 0.5 mK), at 500 random densities
    (catches an edge array shifted, or a dew search on the wrong quantity)."""
    table, _ = fluid
    saturated = CoolProp.AbstractState("HEOS", refrigerants.FLUIDS[table.name])
    for xi in np.random.default_rng(2).uniform(table.xi_min, math.log(table.rho_max), 500):
        rho = math.exp(xi)
        saturated.update(CoolProp.DmassQ_INPUTS, rho, 1.0)
        u_g, span = _span(table, rho)
        assert abs(u_g - saturated.umass()) < 1e-4 * span
        assert table.dew_temperature(saturated.p()) == pytest.approx(saturated.T(), abs=2e-3)


DERIVATIVES = {"dp_drho": ("p", "rho"), "dp_du": ("p", "u"), "dT_drho": ("T", "rho"), "dT_du": ("T", "u"),
               "dh_drho": ("h", "rho"), "dh_du": ("h", "u")}


def test_the_derivatives_are_those_of_the_interpolant(fluid):
    """The derivatives of `state` against its central differences (steps 1e-6 relative), within
    1e-5 of q / (rho or u) at 300 random states (catches a chain-rule term left out, such as dx/dxi,
    a wrong grid factor or sign: errors of 1e-2 and more)."""
    table, _ = fluid
    rng = np.random.default_rng(3)
    for xi, x in zip(rng.uniform(table.xi_min + 0.01, math.log(table.rho_max) - 0.01, 300), rng.uniform(0.01, 0.99, 300)):
        rho, u = _at(table, xi, x)
        state = table.state(rho, u)
        steps = {"rho": 1e-6 * rho, "u": 1e-6 * u}
        for name, (of, wrt) in DERIVATIVES.items():
            d = steps[wrt]
            plus = table.state(rho + d, u) if wrt == "rho" else table.state(rho, u + d)
            minus = table.state(rho - d, u) if wrt == "rho" else table.state(rho, u - d)
            difference = (getattr(plus, of) - getattr(minus, of)) / (2.0 * d)
            scale = abs(getattr(state, of)) / (rho if wrt == "rho" else u)
            assert abs(getattr(state, name) - difference) < 1e-5 * scale, (name, rho, x)


def test_the_derivatives_agree_with_coolprops(fluid):
    """The derivatives against CoolProp's first partial derivatives at 2000 random states, within
    2e-2 of q / (rho or u) (the interpolant's derivative errs by O(dx^2): measured worst 4.3e-3, dp/du
    in the first x interval at rho_min; elsewhere within 1e-3). Catches a derivative of the wrong
    quantity or in the wrong variable (dp/du for dp/drho: errors of order 1)."""
    table, gas = fluid
    keys = {"p": CoolProp.iP, "T": CoolProp.iT, "h": CoolProp.iHmass, "rho": CoolProp.iDmass, "u": CoolProp.iUmass}
    rng = np.random.default_rng(4)
    for xi, x in zip(rng.uniform(table.xi_min, math.log(table.rho_max), 2000), rng.uniform(0.0, 1.0, 2000)):
        rho, u = _at(table, xi, x)
        state = table.state(rho, u)
        _reference(gas, rho, u, state.T)
        for name, (of, wrt) in DERIVATIVES.items():
            other = "u" if wrt == "rho" else "rho"
            reference = gas.first_partial_deriv(keys[of], keys[wrt], keys[other])
            scale = abs(getattr(state, of)) / (rho if wrt == "rho" else u)
            assert abs(getattr(state, name) - reference) < 2e-2 * scale, (name, rho, x, getattr(state, name), reference)


def _inverse_cases(table, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = table.xi_min, math.log(table.rho_max)
    corners = [(lo, 0.0), (lo, 1.0), (hi, 0.0), (hi, 1.0), (lo, 0.5), (hi, 0.5), (0.5 * (lo + hi), 0.0),
               (0.5 * (lo + hi), 1.0)]
    return corners + list(zip(rng.uniform(lo, hi, n), rng.uniform(0.0, 1.0, n)))


@pytest.mark.parametrize("given", ["T", "s", "h"])
def test_the_inverses_give_back_the_state(fluid, given):
    """from_pT, from_ps, from_ph at a state's (p, T / s / h) give back its rho and u within 1e-10
    (measured 4e-12), at 100 random states and on the domain's edges and corners (catches a Newton
    stopped early, a wrong Jacobian or an edge state taken for one outside)."""
    table, _ = fluid
    inverse = {"T": table.from_pT, "s": table.from_ps, "h": table.from_ph}[given]
    for xi, x in _inverse_cases(table, 100, 5):
        rho, u = _at(table, xi, x)
        state = table.state(rho, u)
        rho_back, u_back = inverse(state.p, getattr(state, given))
        assert rho_back == pytest.approx(rho, rel=1e-10) and u_back == pytest.approx(u, rel=1e-10), (xi, x)


def test_from_pT_agrees_with_coolprop(fluid):
    """(rho, u) of from_pT within 1e-4 (rho) and 1e-5 (u) of CoolProp's (p, T) flash over a grid of
    suction and discharge states (measured 5.5e-6 and 1.0e-6)."""
    table, _ = fluid
    gas = CoolProp.AbstractState("HEOS", refrigerants.FLUIDS[table.name])
    p_high = refrigerants.DOMAINS[table.name][1]
    for p in np.geomspace(0.1e5, p_high, 7):
        t_dew = table.dew_temperature(p)
        for temperature in np.linspace(t_dew + 0.1, refrigerants.T_MAX, 6):
            rho, u = table.from_pT(p, temperature)
            gas.update(CoolProp.PT_INPUTS, p, temperature)
            assert rho == pytest.approx(gas.rhomass(), rel=1e-4) and u == pytest.approx(gas.umass(), rel=1e-5)


def _span(table, rho):
    u_g = table.saturated_vapour_energy(rho)
    return u_g, table.internal_energy(rho, 1.0) - u_g


def test_states_outside_the_table_raise_naming_the_fluid_and_the_limit(fluid):
    """Below the dew line, above T_MAX, below rho_min and above rho_max `state` raises
    PropertyRangeError with the fluid and the limit in its message; within the 1e-9 rounding of the
    edges it does not (catches an extrapolation, or a check on the wrong side)."""
    table, _ = fluid
    rho = math.sqrt(table.rho_min * table.rho_max)
    u_g, span = _span(table, rho)
    for u, limit, words in ((u_g - 1e-6 * span, "dew line", "below the dew line"),
                            (u_g + (1.0 + 1e-6) * span, "T_MAX", "T_MAX")):
        with pytest.raises(PropertyRangeError, match=f"^{table.name}: .*{words}") as caught:
            table.state(rho, u)
        assert caught.value.limit == limit and caught.value.fluid == table.name
    for rho_out, limit in ((table.rho_min * (1.0 - 1e-6), "rho_min"), (table.rho_max * (1.0 + 1e-6), "rho_max")):
        with pytest.raises(PropertyRangeError, match=f"^{table.name}: .*{limit}") as caught:
            table.state(rho_out, table.u_g[1])
        assert caught.value.limit == limit
    assert table.state(rho, u_g - 0.5e-9 * span).T > 0.0
    assert table.state(rho, u_g + (1.0 + 0.5e-9) * span).T == pytest.approx(refrigerants.T_MAX, rel=1e-6)
    with pytest.raises(InputError, match="not finite"):
        table.state(rho, math.nan)


def test_an_inverse_outside_the_table_raises_naming_the_fluid_and_the_limit(fluid):
    """(p, T) below the dew point or above T_MAX, (p, h) and (p, s) in the dome, a pressure below the
    dew line's lowest, and a hot state denser than rho_max each raise PropertyRangeError naming
    the fluid and the limit (catches a dome state solved into the metastable vapour, or clamped
    onto a bound and returned)."""
    table, _ = fluid
    p = 2e5
    t_dew = table.dew_temperature(p)
    rho_g, u_g = table.from_pT(p, t_dew)
    dew = table.state(rho_g, u_g)
    cases = [(table.from_pT, (p, t_dew - 1.0), "dew line", f"T = {t_dew - 1.0:.6g} K is below its dew point"),
             (table.from_ph, (p, dew.h - 1e3), "dew line", "below its saturated vapour's enthalpy"),
             (table.from_ps, (p, dew.s - 1.0), "dew line", "below its saturated vapour's entropy"),
             (table.from_pT, (p, refrigerants.T_MAX + 1.0), "T_MAX", "above the table's T_MAX"),
             (table.from_pT, (1e3, 300.0), "rho_min", "rho_min"),
             (table.from_pT, (0.95e4, refrigerants.T_MAX - 1e-6), None, None)]
    saturated = CoolProp.AbstractState("HEOS", refrigerants.FLUIDS[table.name])
    saturated.update(CoolProp.PQ_INPUTS, 1.2 * refrigerants.DOMAINS[table.name][1], 1.0)   # vapour, but denser
    cases.append((table.from_pT, (saturated.p(), saturated.T() + 2.0), "rho_max", "above the table's density rho_max"))
    for inverse, args, limit, words in cases:
        if limit is None:        # inside, next to the rho_min corner: solved
            assert inverse(*args)[0] >= table.rho_min
            continue
        with pytest.raises(PropertyRangeError, match=f"^{table.name}: p = .*{words}") as caught:
            inverse(*args)
        assert caught.value.limit == limit, caught.value


def test_dew_temperature_outside_the_dew_line_raises(fluid):
    table, _ = fluid
    low, high = table.dew_pressure_range
    for p in (0.5 * low, 1.1 * high):
        with pytest.raises(PropertyRangeError, match=table.name):
            table.dew_temperature(p)


def test_the_arrays_are_contiguous_float64_of_the_padded_shapes(fluid):
    """What a C kernel reads through ctypes: C-contiguous float64 arrays, (n_rho + 3, n_x + 3, 6) and
    (n_rho + 3,), under 1 MB per fluid, and `state` returns Python floats (no numpy on the hot path)."""
    table, _ = fluid
    assert table.values.shape == (table.n_rho + 3, table.n_x + 3, 6)
    assert table.u_g.shape == table.u_top.shape == (table.n_rho + 3,)
    for array in (table.values, table.u_g, table.u_top):
        assert array.dtype == np.float64 and array.flags.c_contiguous
    assert table.nbytes < 1e6
    rho = math.sqrt(table.rho_min * table.rho_max)
    state = table.state(rho, table.saturated_vapour_energy(rho) + 1e4)
    assert all(type(v) is float for v in state)


def test_the_module_imports_without_coolprop():
    """Importing compressor.refrigerants does not import CoolProp (an FMU has none)."""
    done = subprocess.run([sys.executable, "-c", "import sys, compressor.refrigerants; "
                           "assert 'CoolProp' not in sys.modules"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """Tables in tmp_path only: the package folder `pkg`, the user cache `cache`, nothing in memory."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(refrigerants, "PACKAGE_TABLES", tmp_path / "pkg")
    monkeypatch.setattr(refrigerants, "_LOADED", {})
    return tmp_path


def test_a_table_is_written_beside_the_module_ignored_by_git_and_read_back(fresh_cache, monkeypatch):
    """The first table() builds and writes into the package folder (with a .gitignore of all), the
    next process reads it back, identical, without building (catches a name that changes between
    write and read)."""
    first = refrigerants.table("R290")
    files = list((fresh_cache / "pkg").glob("*.npz"))
    assert [f.name for f in files] == [refrigerants.file_name("R290", first.coolprop_version)]
    assert (fresh_cache / "pkg" / ".gitignore").read_text().splitlines()[-1] == "*"
    monkeypatch.setattr(refrigerants, "_LOADED", {})
    monkeypatch.setattr(refrigerants, "build_table", lambda *a, **k: pytest.fail("built again"))
    again = refrigerants.table("R290")
    assert again is not first and np.array_equal(again.values, first.values)


@pytest.mark.parametrize("kind", ["truncated", "another dtype", "not finite"])
def test_a_damaged_or_foreign_cache_file_is_built_again_and_replaced(fresh_cache, monkeypatch, kind):
    """A truncated file, or one of float32 values or with a NaN, is not read: the table is built
    again and the file replaced (catches a reader that raises, or returns the damaged values)."""
    good = refrigerants.table("R290")
    path = fresh_cache / "pkg" / refrigerants.file_name("R290", good.coolprop_version)
    if kind == "truncated":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    else:
        values = good.values.astype(np.float32) if kind == "another dtype" else good.values.copy()
        if kind == "not finite":
            values[3, 4, 1] = np.nan
        with open(path, "wb") as fh:
            np.savez(fh, values=values, u_g=good.u_g, u_top=good.u_top, rho_min=good.rho_min, dxi=good.dxi,
                     gas_constant=good.gas_constant, coolprop_version=good.coolprop_version)
    monkeypatch.setattr(refrigerants, "_LOADED", {})
    again = refrigerants.table("R290")
    assert again.values.dtype == np.float64 and np.array_equal(again.values, good.values)
    monkeypatch.setattr(refrigerants, "_LOADED", {})
    monkeypatch.setattr(refrigerants, "build_table", lambda *a, **k: pytest.fail("not replaced"))
    assert np.array_equal(refrigerants.table("R290").values, good.values)


def test_an_unwritable_package_folder_sends_the_table_to_the_user_cache(fresh_cache, monkeypatch):
    blocker = fresh_cache / "not-a-folder"
    blocker.write_text("")
    monkeypatch.setattr(refrigerants, "PACKAGE_TABLES", blocker / "refrigerant_tables")
    built = refrigerants.table("R600a")
    assert (fresh_cache / "cache" / "compressor-fmu" / "refrigerants"
            / refrigerants.file_name("R600a", built.coolprop_version)).is_file()


def test_without_coolprop_a_cached_table_is_read_and_a_missing_one_is_explained(fresh_cache, monkeypatch):
    """Without CoolProp (as in an FMU) a table built from this source by any CoolProp is read; with
    none cached the error says `pip install CoolProp` is needed (catches a reader that needs CoolProp,
    or a bare ImportError)."""
    built = refrigerants.table("R290")
    monkeypatch.setattr(refrigerants, "_LOADED", {})
    monkeypatch.setattr(refrigerants, "_installed_coolprop", lambda: None)
    assert np.array_equal(refrigerants.table("R290").values, built.values)
    with pytest.raises(CompressorError, match=r"no table of R600a .*pip install CoolProp"):
        refrigerants.table("R600a")
